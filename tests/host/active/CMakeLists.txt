# Tests of vergence::active: the active-vision policy driven through a front end of pure
# geometry (no robot, no emulator, no images).
vergence_add_gtest(active_test SOURCES active_mapper_test.cpp LIBS vergence::active)
