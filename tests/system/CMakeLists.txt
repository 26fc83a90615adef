# System tests (label system): whole scenarios through `vergence run`, asserting on metrics.json.
if(TARGET vergence)
  vergence_add_gtest(system_test SOURCES scenarios_test.cpp
    LIBS nlohmann_json::nlohmann_json yaml-cpp LABELS system TIMEOUT 900)
  target_compile_definitions(system_test PRIVATE VERGENCE_EXE="$<TARGET_FILE:vergence>"
    VERGENCE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(system_test vergence)
  # The cooperative grid-mapping scenario (issue #10): two vehicle processes over DDS.
  vergence_add_gtest(system_campus_test SOURCES campus_test.cpp
    LIBS nlohmann_json::nlohmann_json LABELS system TIMEOUT 300)
  target_compile_definitions(system_campus_test PRIVATE VERGENCE_EXE="$<TARGET_FILE:vergence>"
    VERGENCE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(system_campus_test vergence)
endif()
