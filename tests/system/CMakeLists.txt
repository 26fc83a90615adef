# System tests (label system): whole scenarios through `vergence run`, asserting on metrics.json.
if(TARGET vergence)
  vergence_add_gtest(system_test SOURCES scenarios_test.cpp
    LIBS nlohmann_json::nlohmann_json yaml-cpp LABELS system TIMEOUT 900)
  target_compile_definitions(system_test PRIVATE VERGENCE_EXE="$<TARGET_FILE:vergence>")
  add_dependencies(system_test vergence)
endif()
