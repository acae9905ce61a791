# Fuzz targets (README "Reliability"). Each target is one LLVMFuzzerTestOneInput in
# fuzz_<target>.cc, built two ways:
#   QUADTUNE_FUZZ=ON (preset fuzz, clang): a libFuzzer binary fuzz_<target> with ASan + UBSan;
#     ctest runs a short fuzz run from the seed corpora (label fuzz) and replays
#     regressions/<target>/ with the libFuzzer binary (labels fuzz, regression).
#   otherwise (gcc, presets ci/asan/...): fuzz_<target>_replay, the same target with
#     replay_main.cc instead of libFuzzer; ctest replays regressions/<target>/ and the seed
#     corpora with it (labels regression, unit), so a crash found once stays fixed without clang.
# A finding of a fuzz run is kept by copying its file into regressions/<target>/.
set(QUADTUNE_FUZZ_SECONDS 60 CACHE STRING "Time limit of each fuzz run of ctest [s]")
set(QUADTUNE_FUZZ_RUNS 1000000 CACHE STRING "Input limit of each fuzz run of ctest")
set(_fuzz_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(_run ${_fuzz_dir}/run_fuzzer.sh)

# target -> library, seed corpus directories
set(_libs_problem_loader quadtune::problem)
set(_seeds_problem_loader ${PROJECT_SOURCE_DIR}/problems ${PROJECT_SOURCE_DIR}/tests/data/bad_inputs
    ${_fuzz_dir}/corpus/problem_loader)
set(_libs_certificate quadtune::certify)
set(_seeds_certificate ${_fuzz_dir}/corpus/certificate ${PROJECT_SOURCE_DIR}/tests/data/quadratic)

set(_libs_journal quadtune::tune)
set(_seeds_journal ${_fuzz_dir}/corpus/journal)

foreach(target problem_loader certificate journal)
  set(regressions ${_fuzz_dir}/regressions/${target})
  set(seeds)
  foreach(d ${_seeds_${target}})
    if(EXISTS ${d})
      list(APPEND seeds ${d})
    endif()
  endforeach()
  if(QUADTUNE_FUZZ)
    set(bin fuzz_${target})
    add_executable(${bin} fuzz_${target}.cc)
    target_link_libraries(${bin} PRIVATE ${_libs_${target}})
    target_link_options(${bin} PRIVATE -fsanitize=fuzzer)
    set(dict)
    if(EXISTS ${_fuzz_dir}/${target}.dict)
      set(dict -dict=${_fuzz_dir}/${target}.dict)
    endif()
    add_test(NAME fuzz_${target}_run
      COMMAND ${_run} fuzz $<TARGET_FILE:${bin}> ${CMAKE_CURRENT_BINARY_DIR}/work_${target}
        -seed=1 -runs=${QUADTUNE_FUZZ_RUNS} -max_total_time=${QUADTUNE_FUZZ_SECONDS}
        -timeout=30 -rss_limit_mb=2048 -malloc_limit_mb=512 -print_final_stats=1 ${dict} ${seeds})
    set_tests_properties(fuzz_${target}_run PROPERTIES LABELS fuzz
      TIMEOUT 600 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    add_test(NAME fuzz_${target}_regressions COMMAND ${_run} replay $<TARGET_FILE:${bin}> ${regressions})
    set_tests_properties(fuzz_${target}_regressions PROPERTIES LABELS "fuzz;regression"
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  else()
    set(bin fuzz_${target}_replay)
    add_executable(${bin} fuzz_${target}.cc replay_main.cc)
    target_link_libraries(${bin} PRIVATE ${_libs_${target}})
    add_test(NAME fuzz_${target}_regressions COMMAND ${_run} replay $<TARGET_FILE:${bin}> ${regressions})
    set_tests_properties(fuzz_${target}_regressions PROPERTIES LABELS "unit;regression"
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    add_test(NAME fuzz_${target}_seeds COMMAND ${_run} replay $<TARGET_FILE:${bin}> ${seeds})
    set_tests_properties(fuzz_${target}_seeds PROPERTIES LABELS "unit;regression"
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  endif()
endforeach()
