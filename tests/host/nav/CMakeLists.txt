# Tests of vergence::nav: plan parsing and its errors, the steering law, and closed-loop runs of
# the navigator on an integrated bicycle (round trips, obstacle rules, steps).
vergence_add_gtest(nav_test
  SOURCES
    plan_test.cpp
    navigator_test.cpp
  LIBS vergence::nav)
