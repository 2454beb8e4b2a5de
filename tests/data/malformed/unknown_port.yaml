# expect: 6 tree.Repeat.num_cycle | Repeat has no port 'num_cycle' (did you mean 'num_cycles'?)
name: unknown_port
extends: ../../../skills/insertion_common.yaml
tree:
  Repeat:
    num_cycle: 3
    child: Wiggle
