landmarks:
  - {label: a, position: [0, 0, 1], kind: obstacle, radius_m: 0.5}
  - label: b
    position: [1, 2, 3]
