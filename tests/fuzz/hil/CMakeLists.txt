# Fuzz targets of the HIL parsers: the robot config loader (yaml-cpp plus our checks).
vergence_add_fuzzer(fuzz_hil_robot_config SOURCES fuzz_robot_config.cpp LIBS vergence::plant)
# world (issue #8): the scene YAML parser.
vergence_add_fuzzer(fuzz_world_scene SOURCES fuzz_world_scene.cpp LIBS vergence::world)
