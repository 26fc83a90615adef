# §IV of Davison & Murray 2002: out about 5 m along the corridor at x = 0 and back, moving in
# steps (the robot stands still after every 0.5 m so the head can change fixation).
# Schema: docs/nav.md.
name: ground-truth-corridor
mode: steps
step_m: 0.5
speed_mps: 0.3
arrive_tolerance_m: 0.15
laps: 1
waypoints: [[0.0, 5.0], [0.0, 0.0]]
