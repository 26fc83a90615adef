# VERGENCE_SANITIZE: a semicolon list of sanitizers (e.g. "address;undefined") applied to every
# target of the build (the 'asan' preset). Failures abort, so a UBSan report fails its test.
set(VERGENCE_SANITIZE "" CACHE STRING "Sanitizers for the whole build, e.g. address;undefined")
if(VERGENCE_SANITIZE AND NOT CMAKE_CROSSCOMPILING)
  list(JOIN VERGENCE_SANITIZE "," _vergence_san)
  add_compile_options(-fsanitize=${_vergence_san} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${_vergence_san})
endif()
