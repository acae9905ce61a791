# The application layer: one use case per file (typed input -> typed result, and the writer of
# its run file). cli/ parses arguments and calls these; algorithm modules never include app/.
add_library(quadtune_app STATIC member.cc robust_tune.cc run_support.cc stress.cc guarantee.cc tuning_setup.cc evaluate.cc
  certify_map.cc tune_analysis.cc diagnose.cc init.cc pareto.cc work.cc)
add_library(quadtune::app ALIAS quadtune_app)
target_link_libraries(quadtune_app PUBLIC quadtune::cluster quadtune::problem quadtune::assure quadtune::tune
  quadtune::report PRIVATE nlohmann_json::nlohmann_json)
