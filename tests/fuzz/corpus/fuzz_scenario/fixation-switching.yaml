# §V-B: driving on with new features around, the head weighs a saccade to each visible feature
# against staying, over the horizon of its longest saccade. This is the fast head (the
# firmware's default planner limits); fixation-switching-slow is the same with a slow head.
name: fixation-switching
description: continuous fixation switching while driving, fast head (paper §V-B)
world: ../worlds/corridor.yaml
robot: ../robot/default.yaml
head_geometry: ../robot/head-geometry.yaml
plan: ../plans/fixation-switching.yaml
max_sim_time_s: 60
frame_rate_hz: 10
fixation: switching
min_visible_features: 4
