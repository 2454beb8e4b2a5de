# expect: 6 tree.Sequence[0].Wiggle | 'Wiggle' is a leaf (action) and takes no children, got 1
name: leaf_with_children
extends: ../../../skills/insertion_common.yaml
tree:
  Sequence:
    - Wiggle: [Push]
