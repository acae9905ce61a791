# quadtune_add_test(<name> SOURCES ... LIBS ... [LABELS ...])
# One GoogleTest executable per test file; each TEST becomes one CTest entry.
find_package(GTest REQUIRED)
include(GoogleTest)

function(quadtune_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} quadtune::test_utils GTest::gmock GTest::gtest_main)
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  # One variable only: gtest_discover_tests flattens a list of ENVIRONMENT entries. The test
  # presets (CMakePresets.json) also set QUADTUNE_BIN and QUADTUNE_SOURCE_DIR; tests run in
  # the source directory.
  set(env "")
  if(TARGET quadtune)
    set(env "QUADTUNE_BIN=$<TARGET_FILE:quadtune>")
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS "${ARG_LABELS}" ENVIRONMENT "${env}"
    DISCOVERY_TIMEOUT 60)
endfunction()
