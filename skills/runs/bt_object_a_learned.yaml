# yaml-language-server: $schema=../../schemas/run.schema.json
# The behavior-tree skill with parameters learned by PI^BB on Object A, starting from Table I (docs/results.md,
# 'Learning'): the final distribution mean of
#   skillspec tune skills/insertion_bt.yaml --task skills/tasks/object_a.yaml --updates 20 --samples 8 --seed 0
skill: ../insertion_bt.yaml
task: ../tasks/object_a.yaml
seed: 0
set:
  K_xyz: 745.0037638417596
  K_r: 20.940488737579372
  a_x: 1.8013076119700795
  a_y: 2.02715258761865
  a_z: 7.674632182187212
  a_rx: 0.9431681938546406
  a_ry: 0.742985064640739
  a_rz: 4.0084502157615045
  phi_x: 0.5102489834713374
  phi_y: 1.3544697093457851
  phi_rx: -1.9688831401399627
  phi_ry: -0.2477285574523453
  phi_rz: -0.8861519656674157
  f_x: 2.740770249384886
  f_y: 1.1228739992942713
  f_rx: 0.755897639033726
  f_ry: 1.0881900577922927
  f_rz: 0.23685573902401574
