# §V-A: a short straight drive (plan of the select-after-tracking scenario).
name: select-after-tracking
mode: continuous
speed_mps: 0.05
arrive_tolerance_m: 0.15
laps: 1
waypoints: [[0.0, 0.6]]
