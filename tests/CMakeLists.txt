if(QUADTUNE_FUZZ)
  # The clang fuzz build (preset fuzz) builds the fuzz targets only.
  add_subdirectory(fuzz)
  return()
endif()
if(QUADTUNE_SANITIZE)
  # The asan preset builds src/ at -O1 (the code under test, and what the integration tests run
  # as the quadtune binary) and the test code at -Og: half the compile time of -O1 for test files,
  # which only drive the library. gcc 12 at -Og reports maybe-uninitialized where the
  # optimiser cannot follow Eigen and gtest's control flow; the ci preset (-O2) keeps that
  # warning fatal for every file.
  add_compile_options(-Og -Wno-maybe-uninitialized)
endif()
add_subdirectory(test_utils)
foreach(dir common cluster model scenario control rbsmc sim cost certify tune assure problem report app cli integration paper fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
if(QUADTUNE_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
# The layering of src/ (README "Layout"): every include goes down the module order, and
# third-party headers stay in their modules. A plain script, so that it also runs without a build.
add_test(NAME layering.includes COMMAND bash ${PROJECT_SOURCE_DIR}/cmake/check_layers.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(layering.includes PROPERTIES LABELS unit TIMEOUT 60)
add_test(NAME layering.detects_planted_faults COMMAND bash ${PROJECT_SOURCE_DIR}/cmake/check_layers_selftest.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(layering.detects_planted_faults PROPERTIES LABELS unit TIMEOUT 120)
