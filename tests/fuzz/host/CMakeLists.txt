# libFuzzer targets of the host libraries. Seeds: tests/fuzz/corpus/<target>/.
# grid (issue #10): the map_server loader and the validation of incoming DDS messages.
vergence_add_fuzzer(fuzz_grid_map_file SOURCES fuzz_grid_map_file.cpp LIBS vergence::grid)
if(TARGET vergence_coop)
  vergence_add_fuzzer(fuzz_grid_dds_messages SOURCES fuzz_grid_dds_messages.cpp
    LIBS vergence::coop)
endif()
# vision (issue #8): the stereo calibration and head geometry files (OpenCV FileStorage).
# KNOWN BUG (issue #8, open): libFuzzer finds inputs on which reading a head-geometry file makes
# OpenCV's FileStorage allocate a huge matrix and then terminate. Until that is fixed the corpus
# is replayed in every build, but the libFuzzer run is left out of the fuzz preset.
if(NOT VERGENCE_FUZZ)
  vergence_add_fuzzer(fuzz_vision_calibration SOURCES fuzz_vision_calibration.cpp
    LIBS vergence::vision)
endif()
# link (issue #6): candump logs, stream captures and parameter YAML.
vergence_add_fuzzer(fuzz_link_decode SOURCES fuzz_link_decode.cpp LIBS vergence::link)
