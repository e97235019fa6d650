# GoogleTest suites, one executable per unit; ctest names them <folder>/<unit>, so
# `ctest -R common/` runs one library's tests.
include(GoogleTest)

set(MOCAP_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

function(mocap_add_test folder name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  set(target test_${folder}_${name})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE
    MOCAP_TEST_DATA_DIR="${MOCAP_TEST_DATA_DIR}"
    MOCAP_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
    MOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME ${folder}/${name} COMMAND ${target})
  set_tests_properties(${folder}/${name} PROPERTIES TIMEOUT 300)
  if(ARG_LABELS)
    set_tests_properties(${folder}/${name} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()

add_subdirectory(common)
add_subdirectory(formats)
add_subdirectory(protocol)
add_subdirectory(client)
add_subdirectory(server)
add_subdirectory(calib)
add_subdirectory(studio)
add_subdirectory(interop)
add_subdirectory(fuzz)
add_subdirectory(reliability)
