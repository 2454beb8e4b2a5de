# expect: 8 primitives.Push.stiffness_translational | index 3 out of range for 'K' (3 elements)
name: vector_index
abstract: true
parameters:
  K: {value: [500, 500, 500], min: 100, max: 2000}
primitives:
  Push:
    stiffness_translational: $K[3]
