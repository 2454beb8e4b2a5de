# expect: 2 | top level must be a mapping of fields, got a list
- name: x
- tree: Approach
