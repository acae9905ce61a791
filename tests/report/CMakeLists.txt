# The run report (src/report/report.*): unit tests in process; golden files of report.md and
# report.json for runs of problems/smoke.yaml made with the quadtune binary
# (tests/data/golden/report; QUADTUNE_UPDATE_GOLDEN=1 rewrites them); and a headless Chromium
# test of report.html (skipped only when /usr/bin/chromium is absent; setup.sh installs it).
set(_report_tests report_unit_test report_golden_test report_browser_test)
quadtune_add_test(report_unit_test SOURCES report_unit_test.cc
  LIBS quadtune::report quadtune::problem nlohmann_json::nlohmann_json)
quadtune_add_test(report_figures_math_test SOURCES figures_math_test.cc LIBS quadtune::report)
quadtune_add_test(output_dir_test SOURCES output_dir_test.cc LIBS quadtune::report)
quadtune_add_test(report_golden_test SOURCES report_golden_test.cc
  LIBS nlohmann_json::nlohmann_json LABELS integration)
quadtune_add_test(report_browser_test SOURCES report_browser_test.cc
  LIBS nlohmann_json::nlohmann_json LABELS integration)
foreach(target ${_report_tests})
  target_compile_definitions(${target} PRIVATE QUADTUNE_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    QUADTUNE_EXPECTED_VERSION="${PROJECT_VERSION}")
  if(TARGET quadtune)
    # QUADTUNE_BIN of cmake/QuadtuneTesting.cmake does not arrive (see
    # tests/integration/quadtune_process.h): tell the tests where the binary is.
    add_dependencies(${target} quadtune)
    target_compile_definitions(${target} PRIVATE QUADTUNE_TEST_BIN="$<TARGET_FILE:quadtune>")
  endif()
endforeach()
