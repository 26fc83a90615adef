# vergence_transport: the Linux transports that carry headlink between the robot PC and the head
# controller — SocketCAN, USB through libusb (host side), FunctionFS (device side), serial lines
# and ptys, in-process pairs — with the owner lock (one program per link), the message channel
# (headlink's CAN transfers or stream framing over a transport) and the opening of a link named
# on a command line. Both host/ (the client) and hil/ (the emulator's bridges) build on it.
# Linux only: protocol/CMakeLists.txt adds it only when not cross-compiling, so the firmware
# preset never configures it. It uses headlink, the OS, Threads and libusb, nothing of host/.
add_library(vergence_transport
  src/transport.cpp
  src/error.cpp
  src/owner_lock.cpp
  src/inprocess.cpp
  src/serial.cpp
  src/socketcan.cpp
  src/usb.cpp
  src/functionfs.cpp
  src/channel.cpp
  src/connection.cpp)
add_library(vergence::transport ALIAS vergence_transport)
target_include_directories(vergence_transport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vergence_transport
  PUBLIC vergence::headlink Threads::Threads
  PRIVATE PkgConfig::LIBUSB)
vergence_warnings(vergence_transport)
