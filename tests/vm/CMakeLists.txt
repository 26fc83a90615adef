# VM tests: a Debian kernel under QEMU, where SocketCAN (vcan, classic and FD), gpio-sim, a USB
# gadget (dummy_hcd + FunctionFS) and V4L2 capture devices (vivid, vm.camera below) exist for
# real. The programs below run inside the VM (they are
# not ctest entries of their own); `vm.kernel` builds the initramfs around them and boots it.
# Harness: scripts/vm/ (the kernel is downloaded once into ~/.cache/vergence/vm).
function(vergence_vm_program name)
  add_executable(${name} ${ARGN})
  vergence_warnings(${name})
endfunction()

vergence_vm_program(vm_can_test vm_can_test.cpp)
target_link_libraries(vm_can_test PRIVATE vergence::transport GTest::gtest GTest::gtest_main)
vergence_vm_program(vm_usb_test vm_usb_test.cpp)
target_link_libraries(vm_usb_test PRIVATE vergence::transport GTest::gtest GTest::gtest_main)
vergence_vm_program(vm_ffs_echo vm_ffs_echo.cpp)
target_link_libraries(vm_ffs_echo PRIVATE vergence::transport)

# The `vergence` executable links every library of the project (OpenCV among them: ~180 MB of
# shared libraries); the VM gets a lean build of the same main and `head` command instead.
add_executable(vergence_head_vm ${PROJECT_SOURCE_DIR}/host/app/src/main.cpp
                                ${PROJECT_SOURCE_DIR}/host/app/src/cmd_head.cpp
                                ${PROJECT_SOURCE_DIR}/host/app/src/link_options.cpp
                                ${PROJECT_SOURCE_DIR}/host/app/src/live_option.cpp)
target_include_directories(vergence_head_vm PRIVATE ${PROJECT_SOURCE_DIR}/host/app/include)
target_link_libraries(vergence_head_vm PRIVATE vergence::link vergence::gpio vergence::common
                                               vergence::record vergence::headlink_frames
                                               vergence::topics vergence::app_console
                                               vergence::live CLI11::CLI11 nlohmann_json::nlohmann_json)
vergence_warnings(vergence_head_vm)

# Writes a head-controller image (tests/support/test_image.hpp) for `vergence head flash` in the VM.
vergence_vm_program(vm_make_image vm_make_image.cpp)
target_link_libraries(vm_make_image PRIVATE vergence::headlink)

set(_vm_programs vm_can_test vm_usb_test vm_ffs_echo vergence_head_vm fake_head vergence-hil
                 vm_make_image)
if(TARGET vergence_gpio)
  vergence_vm_program(vm_gpio_test vm_gpio_test.cpp)
  target_link_libraries(vm_gpio_test PRIVATE vergence::robot_safety vergence_emulator_bridges
                                             GTest::gtest GTest::gtest_main)
  list(APPEND _vm_programs vm_gpio_test)
endif()

set(_vm_binaries "")
foreach(p IN LISTS _vm_programs)
  list(APPEND _vm_binaries $<TARGET_FILE:${p}>)
endforeach()
add_test(NAME vm.kernel
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/vm/run-tests ${CMAKE_CURRENT_BINARY_DIR}/work
          ${CMAKE_CURRENT_SOURCE_DIR}/cases ${_vm_binaries})
# Cold (first download and module build) about a minute, warm well under one.
set_tests_properties(vm.kernel PROPERTIES LABELS vm TIMEOUT 420 RUN_SERIAL TRUE)

# Live cameras: `vergence run` on the robot path against vergence-hil on a pty, the cameras two
# vivid capture devices through OpenCV's V4L2 backend (tests/vm/camera/t_camera.sh). A VM of
# its own: the full `vergence` brings OpenCV and everything Debian's OpenCV links (about 280 MB
# of shared libraries), which the cases above have no use for.
add_test(NAME vm.camera
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/vm/run-tests ${CMAKE_CURRENT_BINARY_DIR}/work-camera
          ${CMAKE_CURRENT_SOURCE_DIR}/camera $<TARGET_FILE:vergence> $<TARGET_FILE:vergence-hil>)
set_tests_properties(vm.camera PROPERTIES LABELS vm TIMEOUT 600 RUN_SERIAL TRUE)
