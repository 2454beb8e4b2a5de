# expect: 6 fsm | a skill has either 'tree' or 'fsm', not both
name: tree_and_fsm
extends: ../../../skills/insertion_common.yaml
tree: Approach
fsm:
  initial: a
  states:
    a: {terminal: success}
