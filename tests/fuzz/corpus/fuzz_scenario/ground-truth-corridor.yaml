# Davison & Murray 2002, §IV: along a row of artificial features 40 cm apart (surveyed, so the
# map can be checked), tracking every second one on the way out and the others on the way back,
# then re-fixating the first: the drift and the uncertainty grow, then drop at re-fixation.
name: ground-truth-corridor
description: track every second feature out, the others back, re-fixate the first (paper §IV)
world: ../worlds/corridor.yaml
robot: ../robot/default.yaml
head_geometry: ../robot/head-geometry.yaml
plan: ../plans/ground-truth-corridor.yaml
max_sim_time_s: 200
frame_rate_hz: 10
fixation: scripted
script:
  - [f01, f03, f05, f07, f09, f11]
  - [f12, f10, f08, f06, f04, f02]
  - []
refixate: f01
