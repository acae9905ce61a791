add_library(quadtune_model STATIC airframe.cc plant.cc mixer.cc rotors.cc)
add_library(quadtune::model ALIAS quadtune_model)
target_link_libraries(quadtune_model PUBLIC quadtune::common)
