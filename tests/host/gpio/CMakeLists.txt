vergence_add_gtest(gpio_test SOURCES lines_test.cpp LIBS vergence::gpio yaml-cpp)
