quadtune_add_test(common_errors_test SOURCES errors_test.cc LIBS quadtune::common)
quadtune_add_test(common_random_test SOURCES random_test.cc LIBS quadtune::common)
quadtune_add_test(common_matrices_near_test SOURCES matrices_near_test.cc LIBS quadtune::common)
quadtune_add_test(common_trig_test SOURCES trig_test.cc LIBS quadtune::common)
