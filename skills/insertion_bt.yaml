# yaml-language-server: $schema=../schemas/skill.schema.json
# The paper's depth-5 insertion behavior tree (Fig. 2), ticked at 1 kHz.
#
# Fig. 2 has a Repeat at depth 3 whose body is "Aligned? else Wiggle" (a Fallback), then Push, until
# inserted. With BehaviorTree.CPP v4 built-ins that loop is:
#   depth 1  Sequence
#   depth 2    Approach, Contact, ReactiveFallback      <- SUCCESS as soon as Inserted holds
#   depth 3      Inserted, ReactiveSequence             <- the paper's Repeat: re-run on every tick
#   depth 4        ReactiveFallback, Push               <- the paper's Fallback "Aligned or Wiggle"
#   depth 5          Aligned, Wiggle
# Reactive nodes restart at child 0 on every tick, so Aligned is re-checked every 1 ms: when it becomes
# true the running Wiggle is halted and Push starts; when it is lost Push is halted and Wiggle resumes.
# The inner node must be a ReactiveFallback: a plain BT.CPP Fallback resumes at its RUNNING child
# (Wiggle) and would never re-check Aligned while wiggling.
skillspec: 1
name: insertion_bt
description: Peg-in-hole insertion as the paper's depth-5 behavior tree.
extends: insertion_common.yaml
tree:
  Sequence:
    - Approach
    - Contact
    - ReactiveFallback:
        - Inserted
        - ReactiveSequence:
            - ReactiveFallback: [Aligned, Wiggle]
            - Push
