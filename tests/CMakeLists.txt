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
