# Fuzz targets of the HIL parsers: the robot config loader and the fault schedule (yaml-cpp plus
# our checks).
vergence_add_fuzzer(fuzz_hil_robot_config SOURCES fuzz_robot_config.cpp LIBS vergence::plant)
vergence_add_fuzzer(fuzz_hil_faults SOURCES fuzz_faults.cpp LIBS vergence::emulator)
# world (issue #8): the scene YAML parser.
vergence_add_fuzzer(fuzz_world_scene SOURCES fuzz_world_scene.cpp LIBS vergence::world)
