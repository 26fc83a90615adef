# An outdoor campus for the cooperative grid-mapping scenario (Li & Nashashibi 2012; issue #10):
# a straight two-lane road along +z (9 m wide, x from -4.5 to 4.5; the lanes' centres at x = -2,
# the right lane for traffic along +z, and x = +2), sidewalks at |x| ≈ 6, buildings of different
# setbacks and sizes on both sides with gaps between them, posts along the sidewalks, and
# pedestrians (movers) walking or crossing. World frame W: x left, y up, z forward; movers'
# trajectories are on the ground (x_m, z_m). The vehicles are not part of the world: the
# scenario drives them (config/scenarios/two-vehicles-campus.yaml). Schema: docs/vision.md.
name: campus
background: 60
textures:
  asphalt: {type: noise, tile_m: 4.0, texels_per_m: 64, feature_m: 0.3, mean: 70, contrast: 10, seed: 31}
  pavement: {type: checker, tile_m: 1.0, texels_per_m: 32, mean: 140, contrast: 15}
  brick: {type: bricks, tile_m: 2.0, texels_per_m: 64, mean: 120, contrast: 40, seed: 32}
  concrete: {type: noise, tile_m: 4.0, texels_per_m: 64, feature_m: 0.4, mean: 160, contrast: 25, seed: 33}
  metal: {type: uniform, mean: 90}
  clothes: {type: noise, tile_m: 0.5, texels_per_m: 256, feature_m: 0.05, mean: 100, contrast: 50, seed: 34}
roads:
  - {name: road_main, texture: asphalt, from: [0, -40], to: [0, 160], width_m: 9}
  - {name: road_sidewalk_right, texture: pavement, from: [-6.5, -40], to: [-6.5, 160], width_m: 4}
  - {name: road_sidewalk_left, texture: pavement, from: [6.5, -40], to: [6.5, 160], width_m: 4}
  - {name: road_side_street, texture: asphalt, from: [4.5, 33], to: [40, 33], width_m: 7}
buildings:
  # Right of the road (x < 0).
  - {name: building_r1, texture: brick, base: [-14.0, 0, 5.0], size: [10, 12, 18]}
  - {name: building_r2, texture: concrete, base: [-12.0, 0, 32.0], size: [6, 8, 14]}
  - {name: building_r3, texture: brick, base: [-16.5, 0, 55.0], size: [14, 15, 16], yaw_rad: 0.15}
  - {name: building_r4, texture: concrete, base: [-13.0, 0, 80.0], size: [8, 10, 20]}
  - {name: building_r5, texture: brick, base: [-15.0, 0, 108.0], size: [12, 12, 14]}
  - {name: building_r6, texture: concrete, base: [-12.0, 0, 131.0], size: [6, 9, 16]}
  # Left of the road (x > 0); the side street at z = 33 leaves a gap.
  - {name: building_l1, texture: concrete, base: [14.0, 0, -6.0], size: [10, 10, 14]}
  - {name: building_l2, texture: brick, base: [12.5, 0, 17.0], size: [7, 10, 20]}
  - {name: building_l3, texture: concrete, base: [18.0, 0, 48.0], size: [16, 14, 14], yaw_rad: -0.2}
  - {name: building_l4, texture: brick, base: [13.0, 0, 70.0], size: [8, 10, 18]}
  - {name: building_l5, texture: concrete, base: [15.0, 0, 96.0], size: [12, 12, 22]}
  - {name: building_l6, texture: brick, base: [12.0, 0, 123.0], size: [6, 8, 14]}
  - {name: building_l7, texture: brick, base: [24.0, 0, 26.0], size: [8, 9, 8]}
boxes:
  # Posts, bollards and kiosks along the sidewalks, irregularly spaced: structure along the
  # road for the scan matcher (building walls parallel to the road say nothing along it).
  - {name: post_r00, texture: metal, base: [-8.3, 0, -25.0], size: [0.4, 3, 0.4]}
  - {name: post_r01, texture: metal, base: [-8.3, 0, -20.5], size: [0.4, 3, 0.4]}
  - {name: post_r02, texture: metal, base: [-8.3, 0, -14.5], size: [0.4, 3, 0.4]}
  - {name: post_r03, texture: metal, base: [-8.3, 0, -9.5], size: [0.4, 3, 0.4]}
  - {name: kiosk_r04, texture: concrete, base: [-8.8, 0, -2.5], size: [1.5, 2.5, 2.0]}
  - {name: post_r05, texture: metal, base: [-8.3, 0, 3.0], size: [0.4, 3, 0.4]}
  - {name: post_r06, texture: metal, base: [-8.3, 0, 7.0], size: [0.4, 3, 0.4]}
  - {name: post_r07, texture: metal, base: [-8.3, 0, 13.5], size: [0.4, 3, 0.4]}
  - {name: post_r08, texture: metal, base: [-8.3, 0, 18.0], size: [0.4, 3, 0.4]}
  - {name: post_r09, texture: metal, base: [-8.3, 0, 24.0], size: [0.4, 3, 0.4]}
  - {name: post_r10, texture: metal, base: [-8.3, 0, 29.0], size: [0.4, 3, 0.4]}
  - {name: post_r11, texture: metal, base: [-8.3, 0, 36.0], size: [0.4, 3, 0.4]}
  - {name: post_r12, texture: metal, base: [-8.3, 0, 41.5], size: [0.4, 3, 0.4]}
  - {name: kiosk_r13, texture: concrete, base: [-8.8, 0, 45.5], size: [1.5, 2.5, 2.0]}
  - {name: post_r14, texture: metal, base: [-8.3, 0, 52.0], size: [0.4, 3, 0.4]}
  - {name: post_r15, texture: metal, base: [-8.3, 0, 56.5], size: [0.4, 3, 0.4]}
  - {name: post_r16, texture: metal, base: [-8.3, 0, 62.5], size: [0.4, 3, 0.4]}
  - {name: post_r17, texture: metal, base: [-8.3, 0, 67.5], size: [0.4, 3, 0.4]}
  - {name: post_r18, texture: metal, base: [-8.3, 0, 74.5], size: [0.4, 3, 0.4]}
  - {name: post_r19, texture: metal, base: [-8.3, 0, 80.0], size: [0.4, 3, 0.4]}
  - {name: post_r20, texture: metal, base: [-8.3, 0, 84.0], size: [0.4, 3, 0.4]}
  - {name: post_r21, texture: metal, base: [-8.3, 0, 90.5], size: [0.4, 3, 0.4]}
  - {name: kiosk_r22, texture: concrete, base: [-8.8, 0, 95.0], size: [1.5, 2.5, 2.0]}
  - {name: post_r23, texture: metal, base: [-8.3, 0, 101.0], size: [0.4, 3, 0.4]}
  - {name: post_r24, texture: metal, base: [-8.3, 0, 106.0], size: [0.4, 3, 0.4]}
  - {name: post_r25, texture: metal, base: [-8.3, 0, 113.0], size: [0.4, 3, 0.4]}
  - {name: post_r26, texture: metal, base: [-8.3, 0, 118.5], size: [0.4, 3, 0.4]}
  - {name: post_r27, texture: metal, base: [-8.3, 0, 122.5], size: [0.4, 3, 0.4]}
  - {name: post_r28, texture: metal, base: [-8.3, 0, 129.0], size: [0.4, 3, 0.4]}
  - {name: post_r29, texture: metal, base: [-8.3, 0, 133.5], size: [0.4, 3, 0.4]}
  - {name: post_r30, texture: metal, base: [-8.3, 0, 139.5], size: [0.4, 3, 0.4]}
  - {name: kiosk_r31, texture: concrete, base: [-8.8, 0, 144.5], size: [1.5, 2.5, 2.0]}
  - {name: post_l00, texture: metal, base: [8.3, 0, -22.0], size: [0.4, 3, 0.4]}
  - {name: post_l01, texture: metal, base: [8.3, 0, -17.5], size: [0.4, 3, 0.4]}
  - {name: post_l02, texture: metal, base: [8.3, 0, -11.5], size: [0.4, 3, 0.4]}
  - {name: post_l03, texture: metal, base: [8.3, 0, -6.5], size: [0.4, 3, 0.4]}
  - {name: kiosk_l04, texture: concrete, base: [8.8, 0, 0.5], size: [1.5, 2.5, 2.0]}
  - {name: post_l05, texture: metal, base: [8.3, 0, 6.0], size: [0.4, 3, 0.4]}
  - {name: post_l06, texture: metal, base: [8.3, 0, 10.0], size: [0.4, 3, 0.4]}
  - {name: post_l07, texture: metal, base: [8.3, 0, 16.5], size: [0.4, 3, 0.4]}
  - {name: post_l08, texture: metal, base: [8.3, 0, 21.0], size: [0.4, 3, 0.4]}
  - {name: post_l09, texture: metal, base: [8.3, 0, 27.0], size: [0.4, 3, 0.4]}
  - {name: post_l11, texture: metal, base: [8.3, 0, 39.0], size: [0.4, 3, 0.4]}
  - {name: post_l12, texture: metal, base: [8.3, 0, 44.5], size: [0.4, 3, 0.4]}
  - {name: kiosk_l13, texture: concrete, base: [8.8, 0, 48.5], size: [1.5, 2.5, 2.0]}
  - {name: post_l14, texture: metal, base: [8.3, 0, 55.0], size: [0.4, 3, 0.4]}
  - {name: post_l15, texture: metal, base: [8.3, 0, 59.5], size: [0.4, 3, 0.4]}
  - {name: post_l16, texture: metal, base: [8.3, 0, 65.5], size: [0.4, 3, 0.4]}
  - {name: post_l17, texture: metal, base: [8.3, 0, 70.5], size: [0.4, 3, 0.4]}
  - {name: post_l18, texture: metal, base: [8.3, 0, 77.5], size: [0.4, 3, 0.4]}
  - {name: post_l19, texture: metal, base: [8.3, 0, 83.0], size: [0.4, 3, 0.4]}
  - {name: post_l20, texture: metal, base: [8.3, 0, 87.0], size: [0.4, 3, 0.4]}
  - {name: post_l21, texture: metal, base: [8.3, 0, 93.5], size: [0.4, 3, 0.4]}
  - {name: kiosk_l22, texture: concrete, base: [8.8, 0, 98.0], size: [1.5, 2.5, 2.0]}
  - {name: post_l23, texture: metal, base: [8.3, 0, 104.0], size: [0.4, 3, 0.4]}
  - {name: post_l24, texture: metal, base: [8.3, 0, 109.0], size: [0.4, 3, 0.4]}
  - {name: post_l25, texture: metal, base: [8.3, 0, 116.0], size: [0.4, 3, 0.4]}
  - {name: post_l26, texture: metal, base: [8.3, 0, 121.5], size: [0.4, 3, 0.4]}
  - {name: post_l27, texture: metal, base: [8.3, 0, 125.5], size: [0.4, 3, 0.4]}
  - {name: post_l28, texture: metal, base: [8.3, 0, 132.0], size: [0.4, 3, 0.4]}
  - {name: post_l29, texture: metal, base: [8.3, 0, 136.5], size: [0.4, 3, 0.4]}
  - {name: post_l30, texture: metal, base: [8.3, 0, 142.5], size: [0.4, 3, 0.4]}
  - {name: kiosk_l31, texture: concrete, base: [8.8, 0, 147.5], size: [1.5, 2.5, 2.0]}
movers:
  # The pedestrian of the overtaking moment: walking towards the vehicles on the right sidewalk,
  # beside and ahead of the slower vehicle when the faster one overtakes it, so that the slower
  # vehicle hides it from the faster one.
  - name: pedestrian_hidden
    size: [0.5, 1.7, 0.5]
    texture: clothes
    trajectory:
      - {t_s: 0, x_m: -5.6, z_m: 36.0, heading_rad: 3.14159}
      - {t_s: 20, x_m: -5.6, z_m: 12.0, heading_rad: 3.14159}
  # Crossing the road far ahead.
  - name: pedestrian_crossing
    size: [0.5, 1.7, 0.5]
    texture: clothes
    trajectory:
      - {t_s: 0, x_m: -7.0, z_m: 72.0, heading_rad: 1.5708}
      - {t_s: 6, x_m: -7.0, z_m: 72.0, heading_rad: 1.5708}
      - {t_s: 18, x_m: 7.0, z_m: 72.0, heading_rad: 1.5708}
  # Walking towards the vehicles on the left sidewalk.
  - name: pedestrian_left
    size: [0.5, 1.7, 0.5]
    texture: clothes
    trajectory:
      - {t_s: 0, x_m: 6.2, z_m: 62.0, heading_rad: 3.14159}
      - {t_s: 24, x_m: 6.2, z_m: 38.0, heading_rad: 3.14159}
  # Crossing behind the slower vehicle's start.
  - name: pedestrian_start
    size: [0.5, 1.7, 0.5]
    texture: clothes
    trajectory:
      - {t_s: 0, x_m: 6.0, z_m: -2.0, heading_rad: -1.5708}
      - {t_s: 11, x_m: -6.0, z_m: -2.0, heading_rad: -1.5708}
