# libFuzzer targets of headlink; seeds in tests/fuzz/corpus/<target>/ (written by
# headlink-vectors --corpus tests/fuzz/corpus).
vergence_add_fuzzer(fuzz_headlink_messages SOURCES fuzz_messages.cpp LIBS vergence::headlink)
vergence_add_fuzzer(fuzz_headlink_can SOURCES fuzz_can.cpp LIBS vergence::headlink)
vergence_add_fuzzer(fuzz_headlink_stream SOURCES fuzz_stream.cpp LIBS vergence::headlink)
