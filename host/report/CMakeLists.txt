# vergence::report — the outputs of an active-vision run (docs/run-outputs.md): the RunCollector
# sink that reads the typed stream into a RunRecord, the consistency metrics (errors, NEES and
# its χ² bounds), and the writers of metrics.json, the TUM trajectories, map.yaml and the
# self-contained report.html with its SVG figures.
add_library(vergence_report src/collector.cpp src/metrics.cpp src/files.cpp src/report_html.cpp src/svg.cpp)
add_library(vergence::report ALIAS vergence_report)
target_include_directories(vergence_report PUBLIC include)
target_link_libraries(vergence_report PUBLIC vergence::topics vergence::common Eigen3::Eigen
                                      PRIVATE nlohmann_json::nlohmann_json yaml-cpp fmt::fmt)
vergence_warnings(vergence_report)
