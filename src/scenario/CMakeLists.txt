add_library(quadtune_scenario STATIC reference.cc disturbance.cc scenario.cc)
add_library(quadtune::scenario ALIAS quadtune_scenario)
target_link_libraries(quadtune_scenario PUBLIC quadtune::model)
