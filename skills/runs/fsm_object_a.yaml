# yaml-language-server: $schema=../../schemas/run.schema.json
# The FSM baseline on Object A: identical to bt_object_a.yaml except for the `skill:` line.
skill: ../insertion_fsm.yaml
task: ../tasks/object_a.yaml
seed: 0
