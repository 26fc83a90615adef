# tests/cmake: the robot path of `vergence` builds without hil. Configures the project with
# -DVERGENCE_WITH_SIM=OFF in a fresh ${BINARY} (a few seconds: nothing is compiled) and asks ninja
# for everything the `vergence` executable is built from: no source, object or library of hil/
# (nor of host/sim) may be among them. A target on the robot path that names a hil target fails
# the configuration itself (the target does not exist without hil); one that names a hil library
# by its plain name (-lvergence_world) is found in the generated build.ninja.
file(REMOVE_RECURSE "${BINARY}")
execute_process(
  COMMAND "${CMAKE_COMMAND}" -S "${SOURCE}" -B "${BINARY}" -G Ninja
          "-DCMAKE_C_COMPILER=${C_COMPILER}" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}"
          -DVERGENCE_WITH_SIM=OFF
  RESULT_VARIABLE result
  OUTPUT_VARIABLE output
  ERROR_VARIABLE output)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "-DVERGENCE_WITH_SIM=OFF does not configure:\n${output}")
endif()
execute_process(
  COMMAND "${NINJA}" -C "${BINARY}" -t inputs host/app/vergence
  RESULT_VARIABLE result
  OUTPUT_VARIABLE inputs
  ERROR_VARIABLE error)
if(NOT result EQUAL 0 OR inputs STREQUAL "")
  message(FATAL_ERROR "ninja -t inputs host/app/vergence failed (${result}): ${error}")
endif()
string(STRIP "${inputs}" inputs)
string(REPLACE "\n" ";" inputs "${inputs}")
set(bad "")
foreach(input IN LISTS inputs)
  if(input MATCHES "(^|/)(hil|host/sim)/" OR input MATCHES "vergence_(world|plant|emulator|sim)")
    string(APPEND bad "\n  ${input}")
  endif()
endforeach()
if(NOT bad STREQUAL "")
  message(FATAL_ERROR "the robot build of vergence (-DVERGENCE_WITH_SIM=OFF) is built from hil "
                      "or host/sim:${bad}")
endif()
file(STRINGS "${BINARY}/build.ninja" mentions REGEX "vergence_(world|plant|emulator|sim)|/hil/")
foreach(line IN LISTS mentions)
  string(APPEND bad "\n  build.ninja: ${line}")
endforeach()
if(NOT bad STREQUAL "")
  message(FATAL_ERROR "the robot build (-DVERGENCE_WITH_SIM=OFF) still names hil:${bad}")
endif()
list(LENGTH inputs count)
message(STATUS "vergence without the simulator: ${count} inputs, none from hil/ or host/sim")
