# Davison & Murray 2002, §VI: autonomous waypoints up and down the corridor with an automatic
# map, then a second round trip on the same map. The robot must come back to where it started
# knowing where it is: the final error is asserted by tests/system.
name: corridor-round-trip
description: up and down the corridor twice on an automatic map (paper §VI)
world: ../worlds/corridor.yaml
robot: ../robot/default.yaml
head_geometry: ../robot/head-geometry.yaml
plan: ../plans/corridor-round-trip.yaml
max_sim_time_s: 240
frame_rate_hz: 10
fixation: switching
min_visible_features: 2
snapshot_times_s: [25, 50]
