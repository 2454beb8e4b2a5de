# expect: 8 fsm.states.approach.action | 'Inserted' is a condition; a state's action must be an action
name: condition_as_action
extends: ../../../skills/insertion_common.yaml
fsm:
  initial: approach
  states:
    approach:
      action: Inserted
      transitions: [{when: succeeded, to: done}]
    done: {terminal: success}
