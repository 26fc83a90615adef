# vergence_fw_core: the portable head-controller core (fixed point, servo, trajectories, safety,
# odometry, parameters, dispatch). Freestanding C++20: built natively for the host (tests, HIL
# emulator, the host's saccade-cost model) and for Cortex-M4 (the board image).
add_library(vergence_fw_core INTERFACE)
add_library(vergence::fw_core ALIAS vergence_fw_core)
target_include_directories(vergence_fw_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(vergence_fw_core INTERFACE cxx_std_20)
