# §IV: out about 5 m along the corridor, back, and a short way out again so that the head can
# see the first feature once more (plan of the ground-truth-corridor scenario).
name: ground-truth-corridor
mode: continuous
speed_mps: 0.25
arrive_tolerance_m: 0.15
laps: 1
waypoints: [[0.0, 6.5], [0.0, -0.8], [0.0, 0.2]]
