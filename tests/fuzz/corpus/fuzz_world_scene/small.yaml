name: small
background: 30
textures:
  n: {type: noise, tile_m: 0.5, texels_per_m: 64, feature_m: 0.1, seed: 4}
  c: {type: checker, tile_m: 0.5, texels_per_m: 32}
  b: {type: bricks, tile_m: 0.5, texels_per_m: 32}
planes:
  - {name: wall, texture: n, origin: [1, 0, 0], u: [0, 0, 2], v: [0, 1, 0]}
boxes:
  - {name: box, texture: c, base: [0, 0, 2], size: [0.5, 0.5, 0.5], yaw_rad: 0.3}
buildings:
  - {name: house, texture: b, base: [5, 0, 5], size: [4, 3, 4]}
targets:
  - {name: t, centre: [0, 1, 3], facing: [0, 0, -1], size_m: 0.1}
landmarks:
  - {label: t, position: [0, 1, 3], kind: known}
  - {label: box, position: [0, 0.5, 2], kind: obstacle, radius_m: 0.5}
movers:
  - {name: walker, size: [0.5, 1.7, 0.5], texture: n, trajectory: [{t_s: 0, x_m: 0, z_m: 4}, {t_s: 2, x_m: 1, z_m: 4, heading_rad: 1}]}
