# §V-B with a slow head: the same run as fixation-switching, with the head's planner limits
# written into the node's parameters at the start (0.6 rad/s, 3 rad/s²). Saccades cost more
# measurements, so the head must switch less often.
name: fixation-switching-slow
description: continuous fixation switching while driving, slow head (paper §V-B)
world: ../worlds/corridor.yaml
robot: ../robot/default.yaml
head_geometry: ../robot/head-geometry.yaml
plan: ../plans/fixation-switching.yaml
max_sim_time_s: 60
frame_rate_hz: 10
fixation: switching
min_visible_features: 4
head_limits: {max_velocity_rad_s: 0.6, max_accel_rad_s2: 3.0}
