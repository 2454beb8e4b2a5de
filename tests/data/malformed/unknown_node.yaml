# expect: 8 tree.Sequence[2].ReactiveFallback[1].ReactiveSequence[0].Fallback[0] | unknown node 'Aligend' (did you mean 'Aligned'?)
name: unknown_node
extends: ../../../skills/insertion_common.yaml
tree:
  Sequence:
    - Approach
    - Contact
    - ReactiveFallback: [Inserted, {ReactiveSequence: [{Fallback: [Aligend, Wiggle]}, Push]}]
