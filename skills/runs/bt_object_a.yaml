# yaml-language-server: $schema=../../schemas/run.schema.json
# Run the behavior-tree skill on Object A. To run the FSM baseline instead, change the one line `skill:`
# to ../insertion_fsm.yaml (that is all fsm_object_a.yaml does). Paths are relative to this file.
skill: ../insertion_bt.yaml
task: ../tasks/object_a.yaml
seed: 0
