# Tests of vergence::topics: the bus's delivery guarantees (order, drop-oldest without blocking,
# detaching a failing sink, draining at close) and the conversions into ROS's frames.
vergence_add_gtest(topics_test SOURCES bus_test.cpp convert_test.cpp
  LIBS vergence::topics Eigen3::Eigen Threads::Threads)
