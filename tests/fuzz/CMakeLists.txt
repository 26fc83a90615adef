# libFuzzer targets, one file per decoder or parser: tests/fuzz/<area>/fuzz_<thing>.cpp, seeds in
# tests/fuzz/corpus/<target>/. Each area registers its own targets.
vergence_add_subdirectories(protocol firmware hil host)
