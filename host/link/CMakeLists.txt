# vergence_link: the transports between the robot PC and the head controller (SocketCAN, USB via
# libusb, serial/pty, in-process, and the FunctionFS device side) and the headlink client.
add_library(vergence_link
  src/transport.cpp
  src/error.cpp
  src/owner_lock.cpp
  src/inprocess.cpp
  src/serial.cpp
  src/socketcan.cpp
  src/usb.cpp
  src/functionfs.cpp
  src/channel.cpp
  src/clock_sync.cpp
  src/client.cpp
  src/decode.cpp
  src/connection.cpp
  src/params.cpp
  src/updater.cpp)
add_library(vergence::link ALIAS vergence_link)
target_include_directories(vergence_link PUBLIC include)
target_link_libraries(vergence_link PUBLIC vergence::headlink nlohmann_json::nlohmann_json Threads::Threads PRIVATE PkgConfig::LIBUSB yaml-cpp)
vergence_warnings(vergence_link)
