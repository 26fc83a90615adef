# Host tools of headlink: the bus-load calculator, the golden-vector writer and the
# specification generator (docs/protocol.md).
add_executable(headlink-busload busload.cpp)
target_link_libraries(headlink-busload PRIVATE headlink CLI11::CLI11 nlohmann_json::nlohmann_json)
vergence_warnings(headlink-busload)
