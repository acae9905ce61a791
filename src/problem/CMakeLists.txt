add_library(quadtune_problem STATIC problem.cc yaml_reader.cc load.cc save.cc tuning_section.cc uncertainty_section.cc)
add_library(quadtune::problem ALIAS quadtune_problem)
target_link_libraries(quadtune_problem PUBLIC quadtune::cost quadtune::certify quadtune::tune quadtune::assure PRIVATE yaml-cpp)
