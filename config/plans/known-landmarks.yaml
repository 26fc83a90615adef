# §VII of Davison & Murray 2002: straight out to z = 7 m and back, with the three known
# landmarks of config/worlds/corridor.yaml in view. Schema: docs/nav.md.
name: known-landmarks
mode: continuous
speed_mps: 0.3
arrive_tolerance_m: 0.15
laps: 1
waypoints: [[0.0, 7.0], [0.0, 0.0]]
