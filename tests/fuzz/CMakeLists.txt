# libFuzzer targets for every parser of untrusted bytes (-DMOCAP_BUILD_FUZZ=ON with clang;
# scripts/fuzz builds and runs them). Each is also built as a plain replay binary that runs its
# seed corpus, so the entry points compile and run in every build.
set(MOCAP_FUZZ_TARGETS protocol_decode c3d trc camera_yaml matlab_extrinsic journal
  marker_set_yaml bvh)
if(MOCAP_BUILD_FUZZ)
  # The parsers live in the libraries: without coverage instrumentation there libFuzzer only sees
  # the few edges of the *_fuzz.cc file (cov: 13 on camera_yaml) and mutates blind.
  foreach(lib mocap_common mocap_server)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
    target_link_options(${lib} INTERFACE -fsanitize=fuzzer-no-link,address,undefined)
  endforeach()
endif()
foreach(name ${MOCAP_FUZZ_TARGETS})
  if(MOCAP_BUILD_FUZZ)
    add_executable(fuzz_${name} ${name}_fuzz.cc)
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    add_executable(fuzz_${name} ${name}_fuzz.cc replay_main.cc)
  endif()
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  if(name STREQUAL "journal")
    target_link_libraries(fuzz_${name} PRIVATE mocap_server mocap_common)
  else()
    target_link_libraries(fuzz_${name} PRIVATE mocap_common)  # a fuzz build need not build more
  endif()
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()

# In ordinary builds, replay the real files we ship through the C3D and TRC targets.
if(NOT MOCAP_BUILD_FUZZ)
  # And the small seeds (seeds/README.md): 3 frames of the CMU walk, as our writers write them.
  add_test(NAME fuzz/c3d_replay COMMAND fuzz_c3d ${PROJECT_SOURCE_DIR}/data/takes/07_01.c3d
    ${PROJECT_SOURCE_DIR}/data/takes/Eb015pi.c3d ${PROJECT_SOURCE_DIR}/data/takes/Eb015pr.c3d
    ${CMAKE_CURRENT_SOURCE_DIR}/seeds/c3d)
  add_test(NAME fuzz/trc_replay COMMAND fuzz_trc ${PROJECT_SOURCE_DIR}/data/takes/markers_walk.trc
    ${CMAKE_CURRENT_SOURCE_DIR}/seeds/trc)
  # A journal with late views (one merged, one refused: its group has that camera).
  add_test(NAME fuzz/journal_replay COMMAND fuzz_journal ${CMAKE_CURRENT_SOURCE_DIR}/seeds/journal)
  # Inputs that once crashed a target (scripts/fuzz found them), kept as regressions.
  add_test(NAME fuzz/camera_yaml_regressions COMMAND fuzz_camera_yaml
    ${CMAKE_CURRENT_SOURCE_DIR}/regressions/camera_yaml_length_error.yaml
    ${CMAKE_CURRENT_SOURCE_DIR}/regressions/camera_yaml_huge_rows.yaml
    ${CMAKE_CURRENT_SOURCE_DIR}/regressions/camera_yaml_hang_directive.yaml
    ${CMAKE_CURRENT_SOURCE_DIR}/regressions/camera_yaml_hang_header.yaml
    ${CMAKE_CURRENT_SOURCE_DIR}/regressions/camera_yaml_hang_document_line.yaml)
  add_test(NAME fuzz/marker_set_yaml_replay COMMAND fuzz_marker_set_yaml
    ${PROJECT_SOURCE_DIR}/data/markersets ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
  # Our writer's BVH (both skeletons, 3 frames of the CMU walk), another layout, 3 frames of
  # data/takes/131_01.bvh (CMU, cgspeed), and that file whole.
  add_test(NAME fuzz/bvh_replay COMMAND fuzz_bvh ${CMAKE_CURRENT_SOURCE_DIR}/seeds/bvh
    ${PROJECT_SOURCE_DIR}/data/takes/131_01.bvh)
  # The YAML pre-checks shared by every YAML reader, and each reader refusing what hangs OpenCV.
  mocap_add_test(fuzz yaml_guard SOURCES yaml_guard_test.cc LIBS mocap_client mocap_common)
endif()
