# expect: 11 fsm.states.wiggle | state 'wiggle' has no path to a terminal state
name: cannot_terminate
extends: ../../../skills/insertion_common.yaml
fsm:
  initial: approach
  states:
    approach:
      action: Approach
      transitions: [{when: succeeded, to: wiggle}, {when: failed, to: done}]
    done: {terminal: success}
    wiggle:
      action: Wiggle
