# expect: 6 | YAML syntax error
skillspec: 1
name: broken
tree:
  Sequence: [Approach, Contact
  fsm: {}
