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
  set(env "QUADTUNE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  if(TARGET quadtune)
    list(APPEND env "QUADTUNE_BIN=$<TARGET_FILE:quadtune>")
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS "${ARG_LABELS}" ENVIRONMENT "${env}"
    DISCOVERY_TIMEOUT 60)
endfunction()
