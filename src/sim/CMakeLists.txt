add_library(quadtune_sim STATIC closed_loop.cc simulate.cc trace.cc)
add_library(quadtune::sim ALIAS quadtune_sim)
target_link_libraries(quadtune_sim PUBLIC quadtune::control)
