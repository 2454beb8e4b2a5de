# expect: 11 fsm.states.orphan | state 'orphan' is unreachable from the initial state 'approach'
name: unreachable_state
extends: ../../../skills/insertion_common.yaml
fsm:
  initial: approach
  states:
    approach:
      action: Approach
      transitions: [{when: succeeded, to: done}]
    done: {terminal: success}
    orphan:
      action: Wiggle
      transitions: [{when: Inserted, to: done}]
