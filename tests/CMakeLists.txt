# tests/ mirrors the tree. Each folder registers its own tests with labels
# (see cmake/VergenceTesting.cmake).
if(VERGENCE_FUZZ)
  vergence_add_subdirectories(fuzz)
  return()
endif()
# Helpers the tests share (test images, child processes): tests/support.
include_directories(${CMAKE_CURRENT_SOURCE_DIR}/support)
vergence_add_subdirectories(cmake protocol firmware hil host pil vm system fuzz bench)

# Formatting is part of the build's contract: every tracked source is clang-format clean.
find_program(CLANG_FORMAT_PROGRAM clang-format)
find_program(GIT_PROGRAM git)
if(CLANG_FORMAT_PROGRAM AND GIT_PROGRAM AND EXISTS "${PROJECT_SOURCE_DIR}/.git")
  add_test(NAME lint.clang_format COMMAND "${PROJECT_SOURCE_DIR}/scripts/lint")
  set_tests_properties(lint.clang_format PROPERTIES LABELS unit TIMEOUT 300)
endif()

# One naming style for enumerators (snake_case) over host/, hil/, protocol/ and firmware/:
# clang-tidy's readability-identifier-naming through scripts/lint-naming.py, on this build's
# compile database and the firmware preset's (the board code only the cross build compiles).
# Once, in the default build: the sanitizer builds compile the same sources.
find_program(CLANG_TIDY_PROGRAM clang-tidy)
find_package(Python3 COMPONENTS Interpreter)
if(CLANG_TIDY_PROGRAM AND Python3_Interpreter_FOUND AND GIT_PROGRAM AND NOT VERGENCE_SANITIZE
   AND NOT VERGENCE_FUZZ
   AND EXISTS "${PROJECT_SOURCE_DIR}/.git")
  set(_vergence_firmware_build "${PROJECT_SOURCE_DIR}/build/firmware")
  add_test(NAME lint.enumerator_naming
    COMMAND ${Python3_EXECUTABLE} "${PROJECT_SOURCE_DIR}/scripts/lint-naming.py" "${CMAKE_BINARY_DIR}"
            "${_vergence_firmware_build}" -j 2
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set_tests_properties(lint.enumerator_naming PROPERTIES LABELS unit TIMEOUT 600)
endif()
