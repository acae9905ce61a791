quadtune_add_test(tuner_test SOURCES tuner_test.cc LIBS quadtune::tune)
quadtune_add_test(search_space_test SOURCES search_space_test.cc LIBS quadtune::tune)
quadtune_add_test(tune_cli_test SOURCES tune_cli_test.cc LIBS quadtune::problem nlohmann_json::nlohmann_json LABELS integration)
quadtune_add_test(cmaes_test SOURCES cmaes_test.cc LIBS quadtune::tune)
