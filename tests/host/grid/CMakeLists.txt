# Unit tests of vergence_grid, one file per source of host/grid.
foreach(t occupancy_grid map_io scan_matcher local_mapper gps_ekf merge_objective genetic_merger
          map_merge feature_merger moving_objects world2d geodesy laser_log)
  vergence_add_gtest(grid_${t}_test SOURCES ${t}_test.cpp LIBS vergence::grid TIMEOUT 120)
endforeach()
