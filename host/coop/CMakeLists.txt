# vergence_coop: the vehicles share their grids, poses and moving objects over Cyclone DDS, with
# ROS 2 topic names and types (issue #10). See docs/grid.md.
if(NOT CycloneDDS_FOUND)
  message(FATAL_ERROR "host/coop needs Cyclone DDS (Debian: cyclonedds-dev and cyclonedds-tools "
                      "for idlc; scripts/setup installs them). Or leave it out with "
                      "-DVERGENCE_SKIP=\"host/coop;tests/host/coop\".")
endif()
find_program(VERGENCE_IDLC idlc REQUIRED)

# The IDL types, compiled by idlc into C (generated code: built apart, without our warnings).
set(_idl ${CMAKE_CURRENT_SOURCE_DIR}/idl/vergence_coop.idl)
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/idl)
add_custom_command(
  OUTPUT ${_gen}/vergence_coop.c ${_gen}/vergence_coop.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}
  COMMAND ${VERGENCE_IDLC} -x final -o ${_gen} ${_idl}
  DEPENDS ${_idl}
  COMMENT "idlc: ROS 2 message types for vergence_coop")
add_library(vergence_coop_idl STATIC ${_gen}/vergence_coop.c)
target_include_directories(vergence_coop_idl SYSTEM PUBLIC ${_gen})
target_link_libraries(vergence_coop_idl PUBLIC CycloneDDS::ddsc)
set_target_properties(vergence_coop_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)

# vehicle.cpp: one vehicle of the paper's pipeline (local SLAM, GPS EKF, exchange, merge, moving
# objects) fed by the vision::ScanSource/GpsSource interfaces; host/sim runs it in simulation.
add_library(vergence_coop src/messages.cpp src/coop_node.cpp src/vehicle.cpp src/vehicle_topics.cpp
                          src/vehicle_outputs.cpp src/peer_link.cpp src/vehicle_log.cpp
                          src/log_topics.cpp)
add_library(vergence::coop ALIAS vergence_coop)
target_include_directories(vergence_coop PUBLIC include)
target_link_libraries(vergence_coop
  PUBLIC vergence::grid vergence::vision vergence::topics vergence_coop_idl CycloneDDS::ddsc
         nlohmann_json::nlohmann_json
  PRIVATE spdlog::spdlog fmt::fmt)
vergence_warnings(vergence_coop)
