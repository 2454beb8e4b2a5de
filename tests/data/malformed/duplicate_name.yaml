# expect: 5 conditions.Wiggle | duplicate name 'Wiggle': already a primitive
name: duplicate_name
extends: ../../../skills/insertion_common.yaml
conditions:
  Wiggle: {type: Aligned}
tree: Approach
