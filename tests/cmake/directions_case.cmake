# One case of tests/cmake: configures directions_fixture with FIXTURE_CASE=${CASE} in a fresh
# ${BINARY}. With EXPECT empty the configuration must succeed; otherwise it must fail and its
# output match the regular expression EXPECT (the target and the forbidden dependency).
file(REMOVE_RECURSE "${BINARY}")
execute_process(
  COMMAND "${CMAKE_COMMAND}" -S "${FIXTURE}" -B "${BINARY}" -G "${GENERATOR}"
          "-DCMAKE_C_COMPILER=${C_COMPILER}" "-DVERGENCE_CMAKE_DIR=${VERGENCE_CMAKE_DIR}"
          "-DFIXTURE_CASE=${CASE}"
  RESULT_VARIABLE result
  OUTPUT_VARIABLE output
  ERROR_VARIABLE output)
# The message is wrapped at the terminal's width: compare it as one line.
string(REGEX REPLACE "[ \t\r\n]+" " " flat "${output}")
if(EXPECT STREQUAL "")
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "case ${CASE}: the clean layout must configure, but:\n${output}")
  endif()
elseif(result EQUAL 0)
  message(FATAL_ERROR "case ${CASE}: configured, but the direction check must refuse it:\n${output}")
elseif(NOT flat MATCHES "${EXPECT}")
  message(FATAL_ERROR "case ${CASE}: failed, but not with a message matching '${EXPECT}':\n${output}")
else()
  message(STATUS "case ${CASE}: refused as expected")
endif()
