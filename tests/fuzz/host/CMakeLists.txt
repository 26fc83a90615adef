# libFuzzer targets of the host libraries. Seeds: tests/fuzz/corpus/<target>/.
# grid (issue #10): the map_server loader and the validation of incoming DDS messages.
vergence_add_fuzzer(fuzz_grid_map_file SOURCES fuzz_grid_map_file.cpp LIBS vergence::grid)
# grid (issue 19): CARMEN laser logs, as `vergence grid slam` reads them.
vergence_add_fuzzer(fuzz_grid_carmen_log SOURCES fuzz_grid_carmen_log.cpp LIBS vergence::grid)
if(TARGET vergence_coop)
  vergence_add_fuzzer(fuzz_grid_dds_messages SOURCES fuzz_grid_dds_messages.cpp
    LIBS vergence::coop)
  # record (issue 18): a grid vehicle's recorded inputs and exchanges, as its replay takes them.
  vergence_add_fuzzer(fuzz_vehicle_log SOURCES fuzz_vehicle_log.cpp LIBS vergence::coop)
  # grid (issue 19): the laser log of an MCAP recording (LaserScan, Odometry, NavSatFix).
  vergence_add_fuzzer(fuzz_coop_log_topics SOURCES fuzz_coop_log_topics.cpp LIBS vergence::coop)
endif()
# vision (issue #8): the stereo calibration and head geometry files (OpenCV FileStorage).
vergence_add_fuzzer(fuzz_vision_calibration SOURCES fuzz_vision_calibration.cpp
  LIBS vergence::vision)
# link (issue #6): candump logs, stream captures, recorded frames (and the head's status made
# of them) and parameter YAML.
vergence_add_fuzzer(fuzz_link_decode SOURCES fuzz_link_decode.cpp
  LIBS vergence::link vergence::headlink_frames)
# gpio: the robot file's named lines (camera trigger, e-stop, head reset and BOOT0).
if(TARGET vergence_gpio)
  vergence_add_fuzzer(fuzz_gpio_config SOURCES fuzz_gpio_config.cpp LIBS vergence::gpio)
endif()
# topics: CDR, as a recording or a ROS 2 peer hands it over, for every published type.
vergence_add_fuzzer(fuzz_topics_cdr SOURCES fuzz_topics_cdr.cpp LIBS vergence::topics)
# record (issue 18): MCAP files, complete, truncated or damaged.
vergence_add_fuzzer(fuzz_record_reader SOURCES fuzz_record_reader.cpp LIBS vergence::record)
# nav (issue #9): plans of waypoints and obstacle rules.
vergence_add_fuzzer(fuzz_nav_plan SOURCES fuzz_nav_plan.cpp LIBS vergence::nav)
# active (issue 17): the prior-knowledge file, the `landmarks:` of a world file.
vergence_add_fuzzer(fuzz_active_landmarks SOURCES fuzz_active_landmarks.cpp LIBS vergence::active)
# scenario (issue #9): the scenario files of `vergence run`.
vergence_add_fuzzer(fuzz_scenario SOURCES fuzz_scenario.cpp LIBS vergence::scenario)
# The live server's parse of a client's text messages (host/live, docs/live.md).
vergence_add_fuzzer(fuzz_live_client_request SOURCES fuzz_live_client_request.cpp LIBS vergence::live)
# ... and its mapping of an HTTP request's target to a file of the dashboard's.
vergence_add_fuzzer(fuzz_live_www_target SOURCES fuzz_live_www_target.cpp LIBS vergence::live)
# sim: the cooperative-grid scenario files (issue #10, two-vehicles-campus).
if(TARGET vergence_sim)
  vergence_add_fuzzer(fuzz_app_campus_scenario SOURCES fuzz_app_campus_scenario.cpp
    LIBS vergence::sim)
endif()
