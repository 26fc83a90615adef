# §VII: two known landmarks (the corridor's artificial targets, positions from the world file's
# prior knowledge) enter the map with zero covariance, so the world-frame error stays bounded.
# known-landmarks-none is the same run without them, for comparison.
name: known-landmarks
description: out and back with two known landmarks in the map (paper §VII)
world: ../worlds/corridor.yaml
robot: ../robot/default.yaml
head_geometry: ../robot/head-geometry.yaml
plan: ../plans/known-landmarks.yaml
max_sim_time_s: 150
frame_rate_hz: 10
known_landmarks: [target_a, target_b]
