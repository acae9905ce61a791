add_library(quadtune_assure STATIC uncertainty.cc)
add_library(quadtune::assure ALIAS quadtune_assure)
target_link_libraries(quadtune_assure PUBLIC quadtune::cost quadtune::tune)
