# Unit tests of vergence_grid, one file per source of host/grid.
foreach(t occupancy_grid map_io genetic_merger)
  vergence_add_gtest(grid_${t}_test SOURCES ${t}_test.cpp LIBS vergence::grid TIMEOUT 120)
endforeach()
