# vergence::live — the live view (docs/live.md): a Foxglove WebSocket server (Boost.Beast) and
# the sink of the typed stream that feeds it.
add_library(vergence_live src/protocol.cpp src/server.cpp src/live_sink.cpp)
add_library(vergence::live ALIAS vergence_live)
target_include_directories(vergence_live PUBLIC include)
target_link_libraries(vergence_live PUBLIC vergence::topics
                      PRIVATE Boost::headers nlohmann_json::nlohmann_json Threads::Threads)
vergence_warnings(vergence_live)
