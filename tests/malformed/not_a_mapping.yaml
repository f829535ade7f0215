# expect: YAML mapping
- name: x
- group: SE2
