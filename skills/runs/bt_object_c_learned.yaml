# yaml-language-server: $schema=../../schemas/run.schema.json
# The behavior-tree skill with parameters learned by PI^BB on Object C, starting from Table I (docs/results.md,
# 'Learning'): the final distribution mean of
#   skillspec tune skills/insertion_bt.yaml --task skills/tasks/object_c.yaml --updates 20 --samples 8 --seed 0
skill: ../insertion_bt.yaml
task: ../tasks/object_c.yaml
seed: 0
set:
  K_xyz: 469.8844697560961
  K_r: 26.158313310529483
  a_x: 2.6647337633092825
  a_y: 1.9752249486613833
  a_z: 6.936750389769548
  a_rx: 0.7867466791570716
  a_ry: 0.7607914973695793
  a_rz: 3.8643298093560614
  phi_x: 0.16756855640814977
  phi_y: 0.9199124338144665
  phi_rx: -1.7668408863702165
  phi_ry: 0.5290608516221578
  phi_rz: 0.18935262965575328
  f_x: 2.773908187416694
  f_y: 2.1063099823539857
  f_rx: 0.582967928025621
  f_ry: 0.6721262899642917
  f_rz: 0.41949139501171523
