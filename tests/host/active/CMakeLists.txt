# Tests of vergence::active: the active-vision policy driven through a front end of pure
# geometry (no robot, no emulator, no images).
vergence_add_gtest(active_test SOURCES active_mapper_test.cpp landmark_file_test.cpp
  LIBS vergence::active)
target_compile_definitions(active_test PRIVATE VERGENCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
