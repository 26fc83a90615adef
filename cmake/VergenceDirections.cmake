# The directions of the layout (../shared/design/ARCHITECTURE.md), checked when the project is
# configured: a library may only depend downwards. Called once, at the end of the top-level
# CMakeLists.txt, when every target exists.
#
# vergence_forbid_links(FROM <dir>... TO <dir>... [EXCEPT <dir-or-target>...])
#   Every target defined under one of the FROM folders (relative to the project's source root,
#   found by each target's SOURCE_DIR, over BUILDSYSTEM_TARGETS of every directory, recursively)
#   must not depend on a target defined under one of the TO folders — neither directly nor
#   through other targets. Dependencies are read from LINK_LIBRARIES and
#   INTERFACE_LINK_LIBRARIES (so PRIVATE, PUBLIC and INTERFACE links, and a static library's
#   $<LINK_ONLY:...> ones, all count), aliases resolved. Imported targets (the system's packages)
#   are not the project's and are not followed. Targets under tests/ are never in FROM (they
#   may link what they test, from any layer). EXCEPT names the folders (relative to the
#   source root) and the targets that the rule does not start from — host/sim and the `vergence`
#   executable for "host/ never links hil/" — though a path *through* them still counts: a host
#   library that links host/sim reaches hil/ and is refused. A break fails the configuration with
#   FATAL_ERROR, naming the target, the forbidden target and the path between them.
include_guard(GLOBAL)

# Every buildsystem target defined in `dir` and its subdirectories.
function(_vergence_targets_in dir out)
  get_property(targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    _vergence_targets_in("${sub}" sub_targets)
    list(APPEND targets ${sub_targets})
  endforeach()
  set(${out} "${targets}" PARENT_SCOPE)
endfunction()

# The project targets that `target` links (its LINK_LIBRARIES and INTERFACE_LINK_LIBRARIES),
# aliases resolved to the real target, imported targets and plain library names left out.
function(_vergence_linked_targets target out)
  set(deps "")
  foreach(property IN ITEMS LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
    get_target_property(items ${target} ${property})
    if(NOT items)
      continue()
    endif()
    foreach(item IN LISTS items)
      if(item MATCHES "\\$<")
        # A generator expression ($<LINK_ONLY:dep>, $<$<CONFIG:...>:dep>): every name in it that
        # is a target counts, whatever the condition, so that no configuration can break the rule.
        string(REGEX MATCHALL "[A-Za-z0-9_.+-]+(::[A-Za-z0-9_.+-]+)*" names "${item}")
      else()
        set(names "${item}")
      endif()
      foreach(name IN LISTS names)
        if(NOT TARGET "${name}")
          continue()
        endif()
        get_target_property(aliased "${name}" ALIASED_TARGET)
        if(aliased)
          set(name "${aliased}")
        endif()
        get_target_property(imported "${name}" IMPORTED)
        if(NOT imported)
          list(APPEND deps "${name}")
        endif()
      endforeach()
    endforeach()
  endforeach()
  list(REMOVE_DUPLICATES deps)
  set(${out} "${deps}" PARENT_SCOPE)
endfunction()

# The first of `folders` (relative to the project root) that holds `path`, or "" in `out`.
function(_vergence_folder_of path folders out)
  foreach(folder IN LISTS folders)
    set(root "${PROJECT_SOURCE_DIR}/${folder}")
    cmake_path(IS_PREFIX root "${path}" NORMALIZE inside)
    if(inside)
      set(${out} "${folder}" PARENT_SCOPE)
      return()
    endif()
  endforeach()
  set(${out} "" PARENT_SCOPE)
endfunction()

function(vergence_forbid_links)
  cmake_parse_arguments(RULE "" "" "FROM;TO;EXCEPT" ${ARGN})
  if(NOT RULE_FROM OR NOT RULE_TO)
    message(FATAL_ERROR "vergence_forbid_links: give FROM <folder>... and TO <folder>...")
  endif()
  _vergence_targets_in("${PROJECT_SOURCE_DIR}" all_targets)
  set(breaks "")
  foreach(start IN LISTS all_targets)
    get_target_property(start_dir ${start} SOURCE_DIR)
    _vergence_folder_of("${start_dir}" "${RULE_FROM}" from_folder)
    if(from_folder STREQUAL "" OR start IN_LIST RULE_EXCEPT)
      continue()
    endif()
    _vergence_folder_of("${start_dir}" "${RULE_EXCEPT}" except_folder)
    if(NOT except_folder STREQUAL "")
      continue()
    endif()
    # Breadth first over what `start` depends on; `via_<t>` remembers how <t> was reached.
    set(queue ${start})
    set(seen ${start})
    while(queue)
      list(POP_FRONT queue current)
      _vergence_linked_targets(${current} deps)
      foreach(dep IN LISTS deps)
        if(dep IN_LIST seen)
          continue()
        endif()
        list(APPEND seen ${dep})
        set(via_${dep} ${current})
        get_target_property(dep_dir ${dep} SOURCE_DIR)
        _vergence_folder_of("${dep_dir}" "${RULE_TO}" to_folder)
        if(to_folder STREQUAL "")
          list(APPEND queue ${dep})
          continue()
        endif()
        set(chain ${dep})
        set(step ${dep})
        while(NOT step STREQUAL start)
          set(step ${via_${step}})
          list(PREPEND chain ${step})
        endwhile()
        list(JOIN chain " -> " chain_text)
        file(RELATIVE_PATH start_rel "${PROJECT_SOURCE_DIR}" "${start_dir}")
        file(RELATIVE_PATH dep_rel "${PROJECT_SOURCE_DIR}" "${dep_dir}")
        string(APPEND breaks "\n  target '${start}' (${start_rel}) links '${dep}' (${dep_rel}):"
                             " ${chain_text}")
      endforeach()
    endwhile()
  endforeach()
  if(NOT breaks STREQUAL "")
    list(JOIN RULE_FROM "/, " from_text)
    list(JOIN RULE_TO "/, " to_text)
    set(except_text "")
    if(RULE_EXCEPT)
      list(JOIN RULE_EXCEPT ", " except_text)
      set(except_text " (only ${except_text} may)")
    endif()
    message(FATAL_ERROR
      "Layout direction broken: ${from_text}/ must not depend on ${to_text}/${except_text} "
      "(../shared/design/ARCHITECTURE.md, 'Directions that must never be broken').${breaks}\n"
      "Move what the target needs down to a library it may use (the transports are in "
      "protocol/transport, the simulated robot in host/sim), or move the target up.")
  endif()
endfunction()
