# expect: 6 tree.Sequence[0] | a tree node is a mapping with exactly one key
name: node_two_keys
extends: ../../../skills/insertion_common.yaml
tree:
  Sequence:
    - Repeat: [Wiggle]
      num_cycles: 3
