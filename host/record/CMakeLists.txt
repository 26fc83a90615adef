# vergence::record — MCAP files (docs/recording.md, "The file"): the writer (chunks compressed
# with zstd or lz4, message and chunk indexes, statistics, CRCs), the reader (indexed by time
# and topic, or linearly, recovering a truncated file to its last complete chunk), and the
# TopicWriter that records the typed stream of host/topics with ROS 2's conventions.
add_library(vergence_record src/format.cpp src/records.cpp src/compression.cpp src/file_io.cpp
                           src/writer.cpp src/reader.cpp src/recorder.cpp src/stream_reader.cpp
                           src/replay_options.cpp)
add_library(vergence::record ALIAS vergence_record)
target_include_directories(vergence_record PUBLIC include)
target_link_libraries(vergence_record PUBLIC vergence::topics
                      PRIVATE PkgConfig::LIBZSTD PkgConfig::LIBLZ4 ZLIB::ZLIB)
target_compile_definitions(vergence_record PRIVATE VERGENCE_VERSION_TEXT="${PROJECT_VERSION}")
vergence_warnings(vergence_record)
