landmarks:
  - {label: a, position: [0, 0, 1]}
  - {label: a, position: [0, .nan]}
