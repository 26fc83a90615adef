# Davison & Murray 2002, §V-A: five features acquired standing still, one of them tracked alone
# while the robot drives, then, standing again, the choice by V_S: not the tracked feature but
# the one whose measurement does most for the robot's uncertainty.
name: select-after-tracking
description: five features, long tracking of one, then the choice (paper §V-A)
world: ../worlds/corridor.yaml
robot: ../robot/default.yaml
head_geometry: ../robot/head-geometry.yaml
plan: ../plans/select-after-tracking.yaml
max_sim_time_s: 60
frame_rate_hz: 10
fixation: track
initial_features: 5
min_visible_features: 1
final_selection: true
