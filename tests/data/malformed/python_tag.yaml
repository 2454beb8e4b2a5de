# expect: 3 | unsupported YAML tag
name: python_tag
description: !!python/object/apply:os.system ["echo pwned"]
abstract: true
