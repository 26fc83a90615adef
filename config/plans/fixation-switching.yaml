# §V-B of Davison & Murray 2002: driving on steadily while the head switches fixation among the
# features around it. Straight out along the middle of config/worlds/corridor.yaml, 9 m at
# 0.2 m/s (45 s, inside the scenarios' 60 s). Schema: docs/nav.md.
name: fixation-switching
mode: continuous
speed_mps: 0.2
arrive_tolerance_m: 0.15
laps: 1
waypoints: [[0.0, 9.0]]
