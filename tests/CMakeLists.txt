# tests/ mirrors the tree. Each folder registers its own tests with labels
# (see cmake/VergenceTesting.cmake).
if(VERGENCE_FUZZ)
  vergence_add_subdirectories(fuzz)
  return()
endif()
vergence_add_subdirectories(protocol firmware hil host pil vm system fuzz bench)
