name: steps
mode: steps
step_m: 0.5
laps: 2
waypoints:
  - [0.0, 5.0]
  - [0.0, 0.0]
rules:
  - keep: left
    of: bench_1
