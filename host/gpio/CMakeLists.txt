# vergence_gpio: the robot PC's named GPIO lines (camera trigger, e-stop, head reset and BOOT0)
# through libgpiod's C++ API.
add_library(vergence_gpio src/lines.cpp)
add_library(vergence::gpio ALIAS vergence_gpio)
target_include_directories(vergence_gpio PUBLIC include)
target_link_libraries(vergence_gpio PUBLIC Threads::Threads PRIVATE vergence::common PkgConfig::LIBGPIOD yaml-cpp)
vergence_warnings(vergence_gpio)
