# vergence::live — the live view (docs/live.md): a Foxglove WebSocket server (Boost.Beast) and
# the sink of the typed stream that feeds it, and the robot's own dashboard page it serves (www/).
add_library(vergence_live src/protocol.cpp src/server.cpp src/live_sink.cpp src/www.cpp)
add_library(vergence::live ALIAS vergence_live)
target_include_directories(vergence_live PUBLIC include)
target_link_libraries(vergence_live PUBLIC vergence::topics
                      PRIVATE Boost::headers nlohmann_json::nlohmann_json Threads::Threads)
# The dashboard's files of a build that was not installed (live::default_www_root()).
target_compile_definitions(vergence_live PRIVATE
                           VERGENCE_SOURCE_WWW_DIR="${CMAKE_CURRENT_SOURCE_DIR}/www")
vergence_warnings(vergence_live)

# Installed beside the program: <prefix>/share/vergence/www, which default_www_root() finds from
# <prefix>/bin/vergence.
install(DIRECTORY www/ DESTINATION share/vergence/www)
