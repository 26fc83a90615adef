# vergence_link: the headlink client of the robot PC — sessions (Client), one-shot motion with
# arrival and fault reports (motion.hpp), clock sync, parameters
# by name, firmware update and decoding of captures. The transports it talks through are
# vergence::transport (protocol/transport), linked PUBLIC because the client's interface takes a
# transport::MessageChannel.
add_library(vergence_link
  src/clock_sync.cpp
  src/client.cpp
  src/decode.cpp
  src/discover.cpp
  src/motion.cpp
  src/params.cpp
  src/updater.cpp)
add_library(vergence::link ALIAS vergence_link)
target_include_directories(vergence_link PUBLIC include)
target_link_libraries(vergence_link PUBLIC vergence::headlink vergence::transport nlohmann_json::nlohmann_json Threads::Threads PRIVATE vergence::common yaml-cpp)
vergence_warnings(vergence_link)
