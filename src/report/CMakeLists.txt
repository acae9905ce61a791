add_library(quadtune_report STATIC output_dir.cc metrics_json.cc plots.cc render.cc run_data.cc step_response.cc
  report.cc)
add_library(quadtune::report ALIAS quadtune_report)
target_link_libraries(quadtune_report PUBLIC quadtune::cost PRIVATE quadtune::problem
  nlohmann_json::nlohmann_json)
target_compile_definitions(quadtune_report PUBLIC QUADTUNE_VERSION="${PROJECT_VERSION}")
