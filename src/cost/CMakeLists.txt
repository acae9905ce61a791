add_library(quadtune_cost STATIC frequency_response.cc metrics.cc objective.cc run.cc)
add_library(quadtune::cost ALIAS quadtune_cost)
target_link_libraries(quadtune_cost PUBLIC quadtune::sim)
