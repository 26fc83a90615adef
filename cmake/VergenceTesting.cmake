# Test, fuzz and benchmark helpers. Every test carries a label (unit, hil, pil, vm, system, fuzz,
# bench) so that `ctest -L <label>` runs one kind.
include(GoogleTest)

# vergence_add_gtest(<name> SOURCES ... [LIBS ...] [LABELS ...] [TIMEOUT s] [ENVIRONMENT ...]
#                    [PREFIX p])
# One GoogleTest executable; each TEST becomes a ctest entry with the given labels (default unit),
# named PREFIX followed by Suite.Test (`PREFIX record.` lets `ctest -R record` pick a library's).
function(vergence_add_gtest name)
  cmake_parse_arguments(T "" "TIMEOUT;PREFIX" "SOURCES;LIBS;LABELS;ENVIRONMENT" ${ARGN})
  if(VERGENCE_FUZZ)
    return()
  endif()
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  vergence_warnings(${name})
  target_compile_definitions(${name} PRIVATE VERGENCE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             VERGENCE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set(env_property "")
  if(T_ENVIRONMENT)
    set(env_property ENVIRONMENT "${T_ENVIRONMENT}")
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST TEST_PREFIX "${T_PREFIX}"
    PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT} ${env_property})
endfunction()

# vergence_add_fuzzer(<name> SOURCES ... [LIBS ...])
# A libFuzzer target (LLVMFuzzerTestOneInput). Its seed corpus is tests/fuzz/corpus/<name>/.
# In the fuzz build it is linked with libFuzzer and ctest runs it for VERGENCE_FUZZ_SECONDS;
# in the other builds it is linked with a driver that replays the corpus, so every build checks
# that the seeds still decode without a crash or a sanitizer report.
function(vergence_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  set(corpus "${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/${name}")
  add_executable(${name} ${F_SOURCES})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  vergence_warnings(${name})
  if(VERGENCE_FUZZ)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    set(work "${CMAKE_CURRENT_BINARY_DIR}/${name}.corpus")
    file(MAKE_DIRECTORY "${work}")
    # New inputs go to the build tree's corpus, the checked-in seeds are read only.
    add_test(NAME fuzz.${name}
      COMMAND ${name} -seed=${VERGENCE_FUZZ_SEED} -max_total_time=${VERGENCE_FUZZ_SECONDS}
              -timeout=10 -rss_limit_mb=2048
              -malloc_limit_mb=1000000 -print_final_stats=1 "${work}" "${corpus}")
    # A single huge allocation asked for by a corrupt size field (OpenCV's matrices) fails and
    # is reported by the library as an error, as on the robot; the RSS limit still catches real
    # memory growth.
    set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 600 ENVIRONMENT
      "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1;ASAN_OPTIONS=allocator_may_return_null=1")
  else()
    target_sources(${name} PRIVATE "${PROJECT_SOURCE_DIR}/tests/fuzz/replay_main.cpp")
    add_test(NAME fuzz.replay.${name} COMMAND ${name} "${corpus}")
    set_tests_properties(fuzz.replay.${name} PROPERTIES LABELS "fuzz;unit" TIMEOUT 120)
  endif()
endfunction()

# vergence_add_benchmark(<name> SOURCES ... [LIBS ...])
# A Google Benchmark executable in tests/bench (run it with --benchmark_format=json). ctest runs
# it once, briefly, under the label 'bench' so that it cannot rot; no time is asserted.
function(vergence_add_benchmark name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  if(VERGENCE_FUZZ OR VERGENCE_SANITIZE)
    return()
  endif()
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark)
  vergence_warnings(${name})
  target_compile_definitions(${name} PRIVATE VERGENCE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME bench.${name}
    COMMAND ${name} --benchmark_min_time=0.01 --benchmark_format=json
            --benchmark_out=${CMAKE_CURRENT_BINARY_DIR}/${name}.json)
  # VERGENCE_BENCH_BRIEF: a benchmark that measures over a window of wall time (the live view's)
  # keeps it short here.
  set_tests_properties(bench.${name} PROPERTIES LABELS bench TIMEOUT 300
                       ENVIRONMENT VERGENCE_BENCH_BRIEF=1)
endfunction()
