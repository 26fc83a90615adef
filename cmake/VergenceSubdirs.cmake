# vergence_add_subdirectories(<dir>...): add each listed subdirectory that has a CMakeLists.txt.
# Lets a module folder exist in the tree before all of its siblings do.
# VERGENCE_SKIP (a list of paths relative to the source root, e.g. "host/vision;tests/host/vision")
# leaves folders out of a local build while they are being worked on; CI never sets it.
set(VERGENCE_SKIP "" CACHE STRING "Folders (relative to the source root) to leave out of the build")
function(vergence_add_subdirectories)
  foreach(dir IN LISTS ARGN)
    file(RELATIVE_PATH rel "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/${dir}")
    if(rel IN_LIST VERGENCE_SKIP)
      message(STATUS "vergence: skipping ${rel} (VERGENCE_SKIP)")
    elseif(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
      add_subdirectory(${dir})
    endif()
  endforeach()
endfunction()
