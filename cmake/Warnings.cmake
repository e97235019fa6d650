# Warning flags for every target of the project (not for third-party headers, which are SYSTEM).
add_compile_options(-Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
if(MOCAP_WERROR)
  add_compile_options(-Werror)
endif()
