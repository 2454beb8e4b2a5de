# expect: 6 primitives.Contact.speed | Contact: Input should be greater than 0
name: negative_arg
extends: ../../../skills/insertion_common.yaml
primitives:
  Contact:
    speed: -0.01
tree: {Sequence: [Approach, Contact]}
