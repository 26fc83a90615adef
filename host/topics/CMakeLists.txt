# vergence::topics — the typed message stream (docs/topics.md): the messages the pipelines
# publish (ROS 2's own types field for field, and Vergence's where ROS has none), the topic and
# frame names, the conversions from the paper's world frame into ROS's, and the Bus that carries
# them to every sink (inline collectors, queued sinks that drop rather than block).
add_library(vergence_topics src/bus.cpp src/convert.cpp)
add_library(vergence::topics ALIAS vergence_topics)
target_include_directories(vergence_topics PUBLIC include)
target_link_libraries(vergence_topics PUBLIC vergence::common PRIVATE Eigen3::Eigen Threads::Threads)
vergence_warnings(vergence_topics)
