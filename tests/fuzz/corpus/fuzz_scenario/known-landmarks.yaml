# §VII: three known landmarks (signs on posts, positions from the world file's prior knowledge)
# enter the map with zero covariance when the robot comes within 3 m of them, with a patch from
# their survey (RobotPort::surveyed_left_image), so the world-frame error stays bounded.
# known-landmarks-none is the same run without them, for comparison.
#
# The wheels slip six times as much as the robot file says, so that the odometry drifts enough
# over 7 m for the comparison to mean something: 0.06 m/sqrt(m) along the track and 0.03
# rad/sqrt(m) in heading (0.16 m and 0.08 rad after 7 m). The host's odometry model bounds that:
# on a 3 cm step (a frame at 0.3 m/s) the slip is 1.04 cm and 5.2 mrad, which the model's
# fraction + floor form reaches at 0.31 and 0.14 rad/m; it is given 1.25 times as much, because
# the slip grows as the root of the distance and the model linearly, so that shorter steps (the
# three-point turn at the far end) would otherwise be under-modelled. The heading's fraction of
# the turn equals the translation's: longitudinal slip turns the heading by the same fraction.
name: known-landmarks
description: out and back with three known landmarks in the map, slippery wheels (paper §VII)
world: ../worlds/corridor.yaml
robot: ../robot/default.yaml
head_geometry: ../robot/head-geometry.yaml
plan: ../plans/known-landmarks.yaml
max_sim_time_s: 150
frame_rate_hz: 10
known_landmarks: [target_a, target_b, target_c]
slip_scale: 6
odometry_noise: {translation_fraction: 0.4, rotation_fraction: 0.4, rotation_per_m_rad: 0.18}
