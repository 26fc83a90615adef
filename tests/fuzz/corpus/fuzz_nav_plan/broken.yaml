waypoints: [[0, .nan], [1, 2]
speed_mps: -1
rules: [{keep: above, of: &a x}, *a]
laps: 0
