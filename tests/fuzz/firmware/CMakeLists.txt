# libFuzzer targets for the firmware core's parsers.
vergence_add_fuzzer(fuzz_param_store
  SOURCES fuzz_param_store.cpp
  LIBS vergence::fw_core)
vergence_add_fuzzer(fuzz_dispatcher
  SOURCES fuzz_dispatcher.cpp
  LIBS vergence::fw_core)
