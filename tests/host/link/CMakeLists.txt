vergence_add_gtest(link_test
  SOURCES transport_test.cpp inprocess_test.cpp serial_test.cpp socketcan_test.cpp usb_test.cpp
          clock_sync_test.cpp client_test.cpp
  LIBS vergence::link)
