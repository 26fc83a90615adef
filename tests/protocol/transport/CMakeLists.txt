# The transports (protocol/transport): the shared interface, the in-process pairs, serial lines
# and ptys, SocketCAN and USB where the machine has them.
vergence_add_gtest(transport_test
  SOURCES transport_test.cpp inprocess_test.cpp serial_test.cpp socketcan_test.cpp usb_test.cpp
  LIBS vergence::transport)

# One owner per link: the lock, and the serial and CAN paths that take it.
vergence_add_gtest(transport_owner_lock_test SOURCES owner_lock_test.cpp LIBS vergence::transport)
