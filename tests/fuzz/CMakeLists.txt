# libFuzzer targets for every parser of untrusted bytes (-DMOCAP_BUILD_FUZZ=ON with clang;
# scripts/fuzz builds and runs them). Each is also built as a plain replay binary that runs its
# seed corpus, so the entry points compile and run in every build.
set(MOCAP_FUZZ_TARGETS protocol_decode c3d trc camera_yaml matlab_extrinsic journal)
foreach(name ${MOCAP_FUZZ_TARGETS})
  if(MOCAP_BUILD_FUZZ)
    add_executable(fuzz_${name} ${name}_fuzz.cc)
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    add_executable(fuzz_${name} ${name}_fuzz.cc replay_main.cc)
  endif()
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE mocap_server mocap_common)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()

# In ordinary builds, replay the real files we ship through the C3D and TRC targets.
if(NOT MOCAP_BUILD_FUZZ)
  add_test(NAME fuzz/c3d_replay COMMAND fuzz_c3d ${PROJECT_SOURCE_DIR}/data/takes/07_01.c3d
    ${PROJECT_SOURCE_DIR}/data/takes/Eb015pi.c3d ${PROJECT_SOURCE_DIR}/data/takes/Eb015pr.c3d)
  add_test(NAME fuzz/trc_replay COMMAND fuzz_trc ${PROJECT_SOURCE_DIR}/data/takes/markers_walk.trc)
  # Inputs that once crashed a target (scripts/fuzz found them), kept as regressions.
  add_test(NAME fuzz/camera_yaml_regressions COMMAND fuzz_camera_yaml
    ${CMAKE_CURRENT_SOURCE_DIR}/regressions/camera_yaml_length_error.yaml
    ${CMAKE_CURRENT_SOURCE_DIR}/regressions/camera_yaml_huge_rows.yaml
    ${CMAKE_CURRENT_SOURCE_DIR}/regressions/camera_yaml_hang_directive.yaml
    ${CMAKE_CURRENT_SOURCE_DIR}/regressions/camera_yaml_hang_header.yaml)
endif()
