# Li & Nashashibi 2012: two vehicles on the campus road (config/worlds/campus.yaml), each with a
# 270° laser, odometry with slip and a GPS degraded as in the paper: vehicle a with bias (8 m,
# 6 m) and noise sigma 7 m, vehicle b with bias (-9 m, 6 m) and sigma 8 m. Each builds its local
# grid by ML scan matching and localises with the GPS EKF; while they are in range they share
# maps, poses and moving objects over DDS, merge the maps with the dynamic GA and fuse the moving
# objects. Vehicle a drives at 5 m/s in the left lane and overtakes b (2.5 m/s, right lane) at
# about 8 s; between 4 s and 12 s a
# pedestrian walking towards them on the right sidewalk is hidden from a by b: a learns of it
# only through b. tests/system asserts the merge (two cells, 1°) and the recall gain.
kind: cooperative-grid
name: two-vehicles-campus
description: two vehicles merge their grids over DDS; one overtakes the other past a hidden pedestrian
world: ../worlds/campus.yaml
duration_s: 22
scan_period_s: 0.1
gps_period_s: 0.2
exchange_period_s: 0.5
map_every: 2
comm_range_m: 40
generations_per_period: 10
merge_unknown_value: 0.1
# The robust objective (grid/merge_objective.hpp): along a street of parallel walls the paper's
# settles a few metres off on some seeds (docs/grid.md, "Merging inconsistent maps").
merge_objective: robust
grid: {width_cells: 960, height_cells: 240, resolution_m: 0.25}
laser: {fov_deg: 270, resolution_deg: 0.5, max_range_m: 30, range_sigma_m: 0.02, mount_forward_m: 1.5, mount_height_m: 0.5}
odometry: {slip_sigma: 0.03, heading_sigma_rad_per_m: 0.003}
slam: {prob_hit: 0.8, prob_miss: 0.45, occupied_threshold: 0.9, prior_sigma_xy_m: 0.1, prior_sigma_theta_rad: 0.02}
# Moving objects: a return is moving where the map had seen free space and no cell within 2
# cells has given returns for a second (grid::MovingObjectDetector; docs/grid.md).
detection: {radius_m: 20, match_m: 1.0, static_margin_cells: 2, static_after_s: 1.0}
overtaking: {vehicle: a, from_s: 4, to_s: 12, pedestrian: pedestrian_hidden}
vehicles:
  - name: a
    size: [1.8, 1.5, 4.5]
    gps: {bias_x_m: 8, bias_z_m: 6, noise_sigma_m: 7}
    trajectory:  # the left lane, passing b between about 7 s and 10 s
      - {t_s: 0, x_m: 2, z_m: -15, heading_rad: 0}
      - {t_s: 22, x_m: 2, z_m: 95, heading_rad: 0}
  - name: b
    size: [1.8, 1.5, 4.5]
    gps: {bias_x_m: -9, bias_z_m: 6, noise_sigma_m: 8}
    trajectory:
      - {t_s: 0, x_m: -2, z_m: 5, heading_rad: 0}
      - {t_s: 22, x_m: -2, z_m: 60, heading_rad: 0}
