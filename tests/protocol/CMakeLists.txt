# headlink tests: catalogue round trips, golden vectors, compatibility, framing, bus load.
vergence_add_gtest(headlink_messages_test SOURCES messages_test.cpp LIBS vergence::headlink)
vergence_add_gtest(headlink_can_test SOURCES can_test.cpp LIBS vergence::headlink)
vergence_add_gtest(headlink_stream_test SOURCES stream_test.cpp LIBS vergence::headlink)
vergence_add_gtest(headlink_busload_test SOURCES busload_test.cpp
  LIBS vergence::headlink nlohmann_json::nlohmann_json)
target_compile_definitions(headlink_busload_test PRIVATE
  HEADLINK_BUSLOAD="$<TARGET_FILE:headlink-busload>")
add_dependencies(headlink_busload_test headlink-busload)
vergence_add_gtest(headlink_vectors_test SOURCES vectors_test.cpp LIBS headlink_tools)
vergence_add_gtest(headlink_compat_test SOURCES compat_test.cpp LIBS vergence::headlink)
vergence_add_gtest(headlink_spec_test SOURCES spec_test.cpp LIBS headlink_tools fmt::fmt)
vergence_add_gtest(headlink_link_test SOURCES link_test.cpp LIBS vergence::headlink)
vergence_add_gtest(headlink_catalogue_test SOURCES catalogue_test.cpp LIBS vergence::headlink)
vergence_add_subdirectories(transport)
