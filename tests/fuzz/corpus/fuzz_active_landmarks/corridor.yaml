# The default indoor world: a 2 m wide, 2.5 m high corridor running 20 m along +z, the robot
# starting at the origin facing +z (world frame W: x left, y up, z forward). Walls carry
# procedural noise with posters (real photographs from Debian's mrpt-common and opencv-doc,
# read from /usr/share at run time), doors, two benches, small checker targets, and labelled
# landmarks. Schema: docs/vision.md.
name: corridor
background: 20
textures:
  plaster: {type: noise, tile_m: 2.0, texels_per_m: 400, feature_m: 0.08, mean: 150, contrast: 30, seed: 11}
  ceiling: {type: noise, tile_m: 2.0, texels_per_m: 100, feature_m: 0.5, mean: 200, contrast: 10, seed: 12}
  floor: {type: checker, tile_m: 1.0, texels_per_m: 64, mean: 110, contrast: 30}
  door: {type: noise, tile_m: 1.0, texels_per_m: 256, feature_m: 0.2, mean: 90, contrast: 20, seed: 13}
  wood: {type: bricks, tile_m: 0.8, texels_per_m: 256, mean: 120, contrast: 45, seed: 14}
  poster_corners: {type: image, path: /usr/share/doc/opencv-doc/examples/data/home.jpg, tile_m: 1.2}
  poster_terrain: {type: image, path: /usr/share/mrpt/datasets/sample-texture-terrain.jpg, tile_m: 1.2}
  poster_graffiti: {type: image, path: /usr/share/doc/opencv-doc/examples/data/graf1.png, tile_m: 1.2}
  poster_building: {type: image, path: /usr/share/doc/opencv-doc/examples/data/building.jpg, tile_m: 1.0}
  sign_baboon: {type: image, path: /usr/share/doc/opencv-doc/examples/data/baboon.jpg, tile_m: 0.3}
  sign_fruits: {type: image, path: /usr/share/doc/opencv-doc/examples/data/fruits.jpg, tile_m: 0.3}
  sign_butterfly: {type: image, path: /usr/share/doc/opencv-doc/examples/data/butterfly.jpg, tile_m: 0.3}
  marker_a: {type: noise, tile_m: 0.12, texels_per_m: 2000, feature_m: 0.03, mean: 120, contrast: 60, seed: 21}
  marker_b: {type: noise, tile_m: 0.12, texels_per_m: 2000, feature_m: 0.03, mean: 120, contrast: 60, seed: 22}
planes:
  - {name: floor, texture: floor, origin: [1.0, 0.0, -2.0], u: [-2.0, 0.0, 0.0], v: [0.0, 0.0, 20.0]}
  - {name: ceiling, texture: ceiling, origin: [1.0, 2.5, -2.0], u: [-2.0, 0.0, 0.0], v: [0.0, 0.0, 20.0]}
  - {name: left_wall, texture: plaster, origin: [1.0, 0.0, -2.0], u: [0.0, 0.0, 20.0], v: [0.0, 2.5, 0.0], brightness: 0.95}
  - {name: right_wall, texture: plaster, origin: [-1.0, 0.0, 18.0], u: [0.0, 0.0, -20.0], v: [0.0, 2.5, 0.0], brightness: 0.85}
  - {name: end_wall, texture: plaster, origin: [1.0, 0.0, 18.0], u: [-2.0, 0.0, 0.0], v: [0.0, 2.5, 0.0]}
  - {name: back_wall, texture: plaster, origin: [-1.0, 0.0, -2.0], u: [2.0, 0.0, 0.0], v: [0.0, 2.5, 0.0], brightness: 0.9}
  # Posters, 1 cm proud of the walls.
  - {name: poster_1, texture: poster_corners, origin: [0.99, 0.9, 2.5], u: [0.0, 0.0, 1.2], v: [0.0, 0.9, 0.0]}
  - {name: poster_2, texture: poster_graffiti, origin: [-0.99, 0.9, 6.2], u: [0.0, 0.0, -1.2], v: [0.0, 0.95, 0.0]}
  - {name: poster_3, texture: poster_terrain, origin: [0.99, 1.0, 9.0], u: [0.0, 0.0, 1.2], v: [0.0, 0.9, 0.0]}
  - {name: poster_4, texture: poster_building, origin: [0.5, 0.8, 17.99], u: [-1.0, 0.0, 0.0], v: [0.0, 0.75, 0.0]}
  # Doors, 2 cm proud of the walls.
  - {name: door_left, texture: door, origin: [0.98, 0.0, 5.0], u: [0.0, 0.0, 0.9], v: [0.0, 2.0, 0.0]}
  - {name: door_right, texture: door, origin: [-0.98, 0.0, 12.9], u: [0.0, 0.0, -0.9], v: [0.0, 2.0, 0.0]}
boxes:
  - {name: bench_1, texture: wood, base: [0.7, 0.0, 7.5], size: [0.4, 0.45, 1.5]}
  - {name: bench_2, texture: wood, base: [-0.7, 0.0, 14.0], size: [0.4, 0.45, 1.5]}
targets:
  # Signs on posts (30 cm photographs facing the start): the known landmarks of §VII. A checker
  # would not do: its corners look alike, so the search locks on the wrong one. target_a is
  # passed on the way out of the known-landmarks plan; target_b and target_c stand 1.5-2 m
  # beyond its far end (z = 7), within the 3 m at which a landmark enters the map, so that the
  # robot measures them while it turns there.
  - {name: target_a, centre: [0.75, 1.5, 5.0], facing: [0.0, 0.0, -1.0], size_m: 0.3, texture: sign_baboon}
  - {name: target_b, centre: [-0.75, 1.2, 8.5], facing: [0.0, 0.0, -1.0], size_m: 0.3, texture: sign_fruits}
  - {name: target_c, centre: [0.6, 1.0, 9.0], facing: [0.0, 0.0, -1.0], size_m: 0.3, texture: sign_butterfly}
  # §IV: a row of artificial features 40 cm apart on the left wall, positions surveyed (labels
  # f01..f12): the ground truth of the ground-truth-corridor scenario.
  - {name: f01, centre: [0.97, 1.1, 1.6], facing: [-1.0, 0.0, 0.0], size_m: 0.12, texture: marker_a}
  - {name: f02, centre: [0.97, 1.1, 2.0], facing: [-1.0, 0.0, 0.0], size_m: 0.12, texture: marker_b}
  - {name: f03, centre: [0.97, 1.1, 2.4], facing: [-1.0, 0.0, 0.0], size_m: 0.12, texture: marker_a}
  - {name: f04, centre: [0.97, 1.1, 2.8], facing: [-1.0, 0.0, 0.0], size_m: 0.12, texture: marker_b}
  - {name: f05, centre: [0.97, 1.1, 3.2], facing: [-1.0, 0.0, 0.0], size_m: 0.12, texture: marker_a}
  - {name: f06, centre: [0.97, 1.1, 3.6], facing: [-1.0, 0.0, 0.0], size_m: 0.12, texture: marker_b}
  - {name: f07, centre: [0.97, 1.1, 4.0], facing: [-1.0, 0.0, 0.0], size_m: 0.12, texture: marker_a}
  - {name: f08, centre: [0.97, 1.1, 4.4], facing: [-1.0, 0.0, 0.0], size_m: 0.12, texture: marker_b}
  - {name: f09, centre: [0.97, 1.1, 4.8], facing: [-1.0, 0.0, 0.0], size_m: 0.12, texture: marker_a}
  - {name: f10, centre: [0.97, 1.1, 5.2], facing: [-1.0, 0.0, 0.0], size_m: 0.12, texture: marker_b}
  - {name: f11, centre: [0.97, 1.1, 5.6], facing: [-1.0, 0.0, 0.0], size_m: 0.12, texture: marker_a}
  - {name: f12, centre: [0.97, 1.1, 6.0], facing: [-1.0, 0.0, 0.0], size_m: 0.12, texture: marker_b}
landmarks:
  - {label: target_a, position: [0.75, 1.5, 5.0], kind: known}
  - {label: target_b, position: [-0.75, 1.2, 8.5], kind: known}
  - {label: target_c, position: [0.6, 1.0, 9.0], kind: known}
  - {label: bench_1, position: [0.7, 0.45, 7.5], kind: obstacle, radius_m: 0.8}
  - {label: bench_2, position: [-0.7, 0.45, 14.0], kind: obstacle, radius_m: 0.8}
  - {label: f01, position: [0.97, 1.1, 1.6], kind: known}
  - {label: f02, position: [0.97, 1.1, 2.0], kind: known}
  - {label: f03, position: [0.97, 1.1, 2.4], kind: known}
  - {label: f04, position: [0.97, 1.1, 2.8], kind: known}
  - {label: f05, position: [0.97, 1.1, 3.2], kind: known}
  - {label: f06, position: [0.97, 1.1, 3.6], kind: known}
  - {label: f07, position: [0.97, 1.1, 4.0], kind: known}
  - {label: f08, position: [0.97, 1.1, 4.4], kind: known}
  - {label: f09, position: [0.97, 1.1, 4.8], kind: known}
  - {label: f10, position: [0.97, 1.1, 5.2], kind: known}
  - {label: f11, position: [0.97, 1.1, 5.6], kind: known}
  - {label: f12, position: [0.97, 1.1, 6.0], kind: known}
