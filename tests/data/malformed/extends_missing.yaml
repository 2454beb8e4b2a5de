# expect: 3 extends | extended file not found
name: extends_missing
extends: no_such_common.yaml
tree: Approach
