# expect: 6 tree.Repeat.num_cycles | port 'num_cycles' of Repeat expects int, got 'three'
name: mistyped_port
extends: ../../../skills/insertion_common.yaml
tree:
  Repeat:
    num_cycles: three
    child: Wiggle
