# yaml-language-server: $schema=../schemas/skill.schema.json
# Legacy FSM baseline (paper Sec. I, [8]): Approach -> Contact -> Wiggle until Inserted, with a timeout.
# Same parameters, primitives and conditions as the behavior tree; only the control structure differs.
skillspec: 1
name: insertion_fsm
description: Peg-in-hole insertion as a sequential finite-state machine (baseline).
extends: insertion_common.yaml
fsm:
  initial: approach
  states:
    approach:
      action: Approach
      transitions:
        - {when: succeeded, to: contact}
        - {when: failed, to: failed}
    contact:
      action: Contact
      transitions:
        - {when: succeeded, to: wiggle}    # Contact succeeds once the axial force exceeds its threshold
        - {when: failed, to: failed}
    wiggle:
      action: Wiggle
      transitions:
        - {when: Inserted, to: inserted}
        - {after: 30.0, to: timed_out}
    inserted: {terminal: success}
    failed: {terminal: failure}
    timed_out: {terminal: failure}
