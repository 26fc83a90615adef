planes:
  - {texture: missing, origin: [0, 0], u: [1, 0, 0]}
