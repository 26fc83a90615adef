# §VIII of Davison & Murray 2002: two landmarks labelled as obstacles, steer to one side of one
# and to the other side of the other, then out to the far end. In config/worlds/corridor.yaml
# bench_1 stands at (0.7, 7.5) on the left wall and bench_2 at (-0.7, 14.0) on the right wall, so
# the feasible course keeps RIGHT of bench_1 (via point x = 0.7 - 0.9 = -0.2) and LEFT of bench_2
# (via point x = -0.7 + 0.9 = 0.2); both via points stay inside |x| < 0.8. Schema: docs/nav.md.
name: obstacle-course
mode: continuous
speed_mps: 0.3
arrive_tolerance_m: 0.15
laps: 1
waypoints: [[0.0, 16.5]]
rules:
  - {keep: right, of: bench_1, clearance_m: 0.9}
  - {keep: left, of: bench_2, clearance_m: 0.9}
