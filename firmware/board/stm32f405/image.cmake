# vergence_add_image(<name> SOURCES ... [LIBS ...] [DEFINITIONS ...] LINKER_SCRIPT <ld> [STAMP])
# One firmware ELF with its by-products in the build directory: <name>.elf, .bin, .hex, .map
# and <name>.size.txt (section sizes against the budgets). With STAMP the image header is
# filled in (headlink/image.hpp) in the ELF, the .bin and the .hex alike.
function(vergence_add_image name)
  cmake_parse_arguments(I "STAMP" "LINKER_SCRIPT;FLASH_BUDGET;RAM_BUDGET" "SOURCES;LIBS;DEFINITIONS" ${ARGN})
  add_executable(${name} ${I_SOURCES} $<TARGET_OBJECTS:vergence_board_startup>)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS
    "${I_LINKER_SCRIPT};${VERGENCE_BOARD_LD_DIR}/sections.ld;${VERGENCE_BOARD_LD_DIR}/layout.ld")
  target_link_libraries(${name} PRIVATE vergence_board_stm32f405 ${I_LIBS})
  target_compile_definitions(${name} PRIVATE ${I_DEFINITIONS}
    VERGENCE_VERSION_MAJOR=${PROJECT_VERSION_MAJOR}
    VERGENCE_VERSION_MINOR=${PROJECT_VERSION_MINOR}
    VERGENCE_VERSION_PATCH=${PROJECT_VERSION_PATCH})
  vergence_warnings(${name})
  target_compile_options(${name} PRIVATE ${VERGENCE_BOARD_OPT})
  target_link_options(${name} PRIVATE -L${VERGENCE_BOARD_LD_DIR} -T${I_LINKER_SCRIPT}
    -Wl,-Map=${CMAKE_BINARY_DIR}/${name}.map -Wl,--cref)
  # Images and their by-products go to the top of the build tree (build/firmware/...).
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  set(out ${CMAKE_BINARY_DIR}/${name})
  set(version ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}.${PROJECT_VERSION_PATCH})
  if(I_STAMP)
    add_dependencies(${name} vergence_image_tool)
    add_custom_command(TARGET ${name} POST_BUILD
      COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${name}> ${out}.raw.bin
      COMMAND ${VERGENCE_IMAGE_TOOL} stamp ${out}.raw.bin ${out}.bin ${out}.header.bin ${version} ${name}
      COMMAND ${CMAKE_OBJCOPY} --update-section .image_header=${out}.header.bin $<TARGET_FILE:${name}>
      COMMAND ${CMAKE_OBJCOPY} -I binary -O ihex --change-addresses 0x08010000 ${out}.bin ${out}.hex
      COMMAND ${VERGENCE_IMAGE_TOOL} check ${out}.bin
      VERBATIM)
  else()
    add_custom_command(TARGET ${name} POST_BUILD
      COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${name}> ${out}.bin
      COMMAND ${CMAKE_OBJCOPY} -O ihex $<TARGET_FILE:${name}> ${out}.hex
      VERBATIM)
  endif()
  if(NOT I_FLASH_BUDGET)
    set(I_FLASH_BUDGET 131072)
  endif()
  if(NOT I_RAM_BUDGET)
    set(I_RAM_BUDGET 65536)
  endif()
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DELF=$<TARGET_FILE:${name}> -DSIZE_TOOL=${CMAKE_SIZE}
            -DREPORT=${out}.size.txt -DFLASH_BUDGET=${I_FLASH_BUDGET} -DRAM_BUDGET=${I_RAM_BUDGET}
            -P ${VERGENCE_BOARD_DIR}/size_report.cmake
    VERBATIM)
endfunction()
