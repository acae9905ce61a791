# Problem files: the loader and writer on good input, and the bad-input corpus
# (tests/data/bad_inputs, see its expected.txt) in process and through the quadtune binary.
quadtune_add_test(problem_load_test SOURCES load_test.cc LIBS quadtune::problem)
quadtune_add_test(problem_bad_input_corpus_test SOURCES bad_input_corpus_test.cc
  LIBS quadtune::problem LABELS unit)

# The corpus cases become tests when the test binary is discovered (when the
# environment of ctest is not there yet): give the binaries the source directory, and rebuild
# (so rediscover) when the manifest or the set of case files changes.
foreach(target problem_load_test problem_bad_input_corpus_test)
  target_compile_definitions(${target} PRIVATE QUADTUNE_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
file(GLOB _quadtune_bad_inputs CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/tests/data/bad_inputs/*.yaml)
set_source_files_properties(bad_input_corpus_test.cc PROPERTIES OBJECT_DEPENDS
  "${PROJECT_SOURCE_DIR}/tests/data/bad_inputs/expected.txt;${_quadtune_bad_inputs}")
if(TARGET quadtune)
  # The end-to-end half runs the binary: build it first, and tell the test where it is in case
  # QUADTUNE_BIN is not in the environment (see tests/integration/quadtune_process.h).
  add_dependencies(problem_bad_input_corpus_test quadtune)
  target_compile_definitions(problem_bad_input_corpus_test PRIVATE
    QUADTUNE_TEST_BIN="$<TARGET_FILE:quadtune>")
endif()
