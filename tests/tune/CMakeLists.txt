quadtune_add_test(tuner_test SOURCES tuner_test.cc LIBS quadtune::tune)
quadtune_add_test(search_space_test SOURCES search_space_test.cc LIBS quadtune::tune)
