# Bad scene: a YAML syntax error (an unclosed bracket, noticed at the next key, line 7).
# expect: 7: YAML syntax error
# expect-errors: 1
name: bad
world:
  size: [10.0, 8.0
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 1.7, 0], partner: ugv1}

