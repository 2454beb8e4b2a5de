# yaml-language-server: $schema=../schemas/skill.schema.json
# The paper's depth-5 insertion behavior tree (Fig. 2), ticked at 1 kHz.
#
# Fig. 2 has a Repeat at depth 3 whose body is "Aligned? else Wiggle", then Push, until inserted. With
# BT.CPP built-ins that loop is the ReactiveFallback/ReactiveSequence pair below:
#   depth 1  Sequence
#   depth 2    Approach, Contact, ReactiveFallback      <- returns SUCCESS as soon as Inserted holds
#   depth 3      Inserted, ReactiveSequence             <- the paper's Repeat: re-run every tick
#   depth 4        Fallback, Push
#   depth 5          Aligned, Wiggle
# Reactive nodes restart at child 0 on every tick, so Aligned is re-checked every 1 ms; when alignment
# is lost, the running Push is halted and Wiggle resumes.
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
            - Fallback: [Aligned, Wiggle]
            - Push
