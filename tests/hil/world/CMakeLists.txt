vergence_add_gtest(world_scene_test SOURCES scene_test.cpp LIBS vergence::world)
vergence_add_gtest(world_renderer_test SOURCES renderer_test.cpp LIBS vergence::world)
vergence_add_gtest(world_sensors_test SOURCES sensors_test.cpp LIBS vergence::world)
