# Bad-input case: the top level is a list, not a mapping.
- schema_version: 1
- name: x
