add_library(quadtune_cli STATIC cli.cc simulate_command.cc check_command.cc tune_command.cc reproduce_command.cc verify_command.cc check_certificate_command.cc
  report_command.cc stress_command.cc guarantee_command.cc evaluate_command.cc certify_map_command.cc init_command.cc pareto_command.cc
  progress.cc)
add_library(quadtune::cli ALIAS quadtune_cli)
target_link_libraries(quadtune_cli PUBLIC quadtune::app quadtune::problem quadtune::report quadtune::tune PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json)
if(TARGET quadtune::certify)
  target_link_libraries(quadtune_cli PUBLIC quadtune::certify)
endif()

add_executable(quadtune main.cc)
target_link_libraries(quadtune PRIVATE quadtune::cli)
install(TARGETS quadtune)
