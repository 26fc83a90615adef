# The typed stream (host/topics): what a publish costs the pipeline with the run's collector
# inline, with a queued sink behind it, and with nobody wanting the topic.
vergence_add_benchmark(bench_topics SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_topics.cpp
  LIBS vergence::topics vergence::report)
