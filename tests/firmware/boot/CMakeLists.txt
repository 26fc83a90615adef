# Host tests of the bootloader's logic (firmware/boot) against a simulated flash, and of the
# image format and SHA-256 it checks (protocol/include/headlink/image.hpp, sha256.hpp).
add_library(vergence_boot_logic_host STATIC ${PROJECT_SOURCE_DIR}/firmware/boot/src/updater.cpp)
target_include_directories(vergence_boot_logic_host PUBLIC ${PROJECT_SOURCE_DIR}/firmware/boot/include)
target_link_libraries(vergence_boot_logic_host PUBLIC vergence::headlink)
vergence_warnings(vergence_boot_logic_host)

vergence_add_gtest(sha256_test SOURCES sha256_test.cpp LIBS vergence::headlink)
vergence_add_gtest(image_test SOURCES image_test.cpp LIBS vergence::headlink)
vergence_add_gtest(updater_test SOURCES updater_test.cpp sim_flash.cpp LIBS vergence_boot_logic_host)
