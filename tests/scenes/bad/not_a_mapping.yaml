# Bad scene: a scene that is a list.
# expect: 4: a scene file must be a mapping
# expect-errors: 1
- name: bad  # <-
