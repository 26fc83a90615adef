# vergence_link: the transports between the robot PC and the head controller (SocketCAN, USB via
# libusb, serial/pty, in-process, and the FunctionFS device side) and the headlink client.
add_library(vergence_link
  src/transport.cpp
  src/error.cpp
  src/inprocess.cpp
  src/serial.cpp
  src/socketcan.cpp
  src/usb.cpp
  src/functionfs.cpp
  src/channel.cpp
  src/clock_sync.cpp
  src/client.cpp)
add_library(vergence::link ALIAS vergence_link)
target_include_directories(vergence_link PUBLIC include)
target_link_libraries(vergence_link PUBLIC vergence::headlink Threads::Threads PRIVATE PkgConfig::LIBUSB)
vergence_warnings(vergence_link)
