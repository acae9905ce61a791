add_library(quadtune_common STATIC errors.cc)
add_library(quadtune::common ALIAS quadtune_common)
target_include_directories(quadtune_common PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(quadtune_common PUBLIC quadtune::build_options Eigen3::Eigen)
