# expect: 6 tree.Sequence[0].Inverter | Inverter is a decorator and takes exactly 1 child, got 2
name: wrong_child_count
extends: ../../../skills/insertion_common.yaml
tree:
  Sequence:
    - Inverter: [Aligned, Stuck]
