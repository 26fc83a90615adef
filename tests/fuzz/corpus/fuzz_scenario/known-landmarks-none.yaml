# The baseline of known-landmarks: the same plan with an automatic map only.
name: known-landmarks-none
description: out and back with an automatic map only (baseline of known-landmarks)
world: ../worlds/corridor.yaml
robot: ../robot/default.yaml
head_geometry: ../robot/head-geometry.yaml
plan: ../plans/known-landmarks.yaml
max_sim_time_s: 150
frame_rate_hz: 10
