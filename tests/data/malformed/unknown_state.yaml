# expect: 9 fsm.states.approach.transitions[0].to | unknown state 'dnoe' (did you mean 'done'?)
name: unknown_state
extends: ../../../skills/insertion_common.yaml
fsm:
  initial: approach
  states:
    approach:
      action: Approach
      transitions: [{when: succeeded, to: dnoe}]
    done: {terminal: success}
