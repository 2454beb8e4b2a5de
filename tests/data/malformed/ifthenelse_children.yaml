# expect: 5 tree.IfThenElse | IfThenElse is a control and takes 2 to 3 children, got 1
name: ifthenelse_children
extends: ../../../skills/insertion_common.yaml
tree:
  IfThenElse: [Aligned]
