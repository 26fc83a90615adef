# firmware/: core (portable, also built for the host), board/<board> and boot (cross only).
vergence_add_subdirectories(core)
if(CMAKE_CROSSCOMPILING)
  vergence_add_subdirectories(board boot)
endif()
