# Host tools of headlink: the bus-load calculator, the golden-vector writer and the
# specification generator (docs/protocol.md).
add_executable(headlink-busload busload.cpp)
target_link_libraries(headlink-busload PRIVATE headlink CLI11::CLI11 nlohmann_json::nlohmann_json)
vergence_warnings(headlink-busload)

add_library(headlink_tools INTERFACE)
target_include_directories(headlink_tools INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(headlink_tools INTERFACE headlink)

add_executable(headlink-vectors vectors_main.cpp)
target_link_libraries(headlink-vectors PRIVATE headlink_tools CLI11::CLI11)
vergence_warnings(headlink-vectors)

add_executable(headlink-spec spec_main.cpp)
target_link_libraries(headlink-spec PRIVATE headlink_tools CLI11::CLI11 fmt::fmt)
vergence_warnings(headlink-spec)
