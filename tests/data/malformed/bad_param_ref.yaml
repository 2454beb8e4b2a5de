# expect: 7 primitives.Push.stiffness_translational | unknown parameter '$K_xzy' (did you mean 'K_xyz'?)
name: bad_param_ref
extends: ../../../skills/insertion_common.yaml
tree: {Sequence: [Approach, Push]}
primitives:
  Push:
    stiffness_translational: $K_xzy
