# Host tests of the bootloader's logic (firmware/boot) against a simulated flash, and of the
# image format and SHA-256 it checks (protocol/include/headlink/image.hpp, sha256.hpp).
vergence_add_gtest(sha256_test SOURCES sha256_test.cpp LIBS vergence::headlink)
vergence_add_gtest(image_test SOURCES image_test.cpp LIBS vergence::headlink)
vergence_add_gtest(updater_test SOURCES updater_test.cpp sim_flash.cpp LIBS vergence::boot_logic)
vergence_add_gtest(boot_server_test SOURCES server_test.cpp sim_flash.cpp LIBS vergence::boot_logic)
