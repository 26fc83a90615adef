# §VIII: two benches labelled as obstacles; the plan keeps right of bench_1 and left of bench_2,
# steering on the current estimate, then goes on to the end of the corridor.
name: obstacle-course
description: keep right of bench_1, left of bench_2, on to the end (paper §VIII)
world: ../worlds/corridor.yaml
robot: ../robot/default.yaml
head_geometry: ../robot/head-geometry.yaml
plan: ../plans/obstacle-course.yaml
max_sim_time_s: 120
frame_rate_hz: 10
obstacles: [bench_1, bench_2]
