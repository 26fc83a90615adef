# Host dependencies, all from Debian packages (scripts/setup installs them). Found once here so
# that every module links the same imported targets.
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d videoio highgui)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
pkg_check_modules(LIBGPIOD REQUIRED IMPORTED_TARGET libgpiodcxx)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
# The MCAP recorder's chunk compressions and its CRC-32 (host/record).
pkg_check_modules(LIBZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LIBLZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)
# WGS-84 geodesy: NavSatFix fixes to and from the grid vehicles' local tangent plane (host/grid).
pkg_check_modules(GEOGRAPHICLIB REQUIRED IMPORTED_TARGET geographiclib)
# The live view's WebSocket and HTTP server (host/live): Boost.Beast, header-only.
find_package(Boost 1.74 REQUIRED)
find_package(CycloneDDS QUIET)
