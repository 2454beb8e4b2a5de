# expect: 6 primitives.Push.push_forc | unknown field 'push_forc' (did you mean 'push_force'?)
name: unknown_arg
extends: ../../../skills/insertion_common.yaml
primitives:
  Push:
    push_forc: 3.0
tree: {Sequence: [Approach, Push]}
