# Grid mapping benchmark (issue #10): objective evaluations per second, GA merging against the
# ORB + RANSAC baseline over random trials; writes bench_grid_summary.json.
vergence_add_benchmark(bench_grid SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_grid.cpp
  LIBS vergence::grid nlohmann_json::nlohmann_json)
