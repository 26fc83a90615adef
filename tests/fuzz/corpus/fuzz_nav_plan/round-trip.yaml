# §VI of Davison & Murray 2002: autonomous round trips up and down the corridor
# (config/worlds/corridor.yaml: 2 m wide, x in [-1, 1], z from -2 to 18). From the origin up to
# z = 6 m and back to the origin, twice, driving continuously. Schema: docs/nav.md.
name: corridor-round-trip
mode: continuous
speed_mps: 0.3
arrive_tolerance_m: 0.15
laps: 2
waypoints: [[0.0, 6.0], [0.0, 0.0]]   # [x_m, z_m] in W
