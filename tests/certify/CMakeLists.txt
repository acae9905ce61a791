quadtune_add_test(certify_theorem_test SOURCES theorem_test.cc LIBS quadtune::certify)
quadtune_add_test(certify_rates_test SOURCES rates_test.cc LIBS quadtune::certify)
quadtune_add_test(certify_verify_test SOURCES verify_test.cc
  LIBS quadtune::certify quadtune::problem nlohmann_json::nlohmann_json)
quadtune_add_test(certify_problem_cli_test SOURCES problem_cli_test.cc LIBS quadtune::problem)
quadtune_add_test(certify_margin_test SOURCES margin_test.cc LIBS quadtune::certify)
quadtune_add_test(certify_mutation_test SOURCES mutation_test.cc
  LIBS quadtune::certify quadtune::problem nlohmann_json::nlohmann_json)
quadtune_add_test(certify_interval_test SOURCES interval_test.cc
  LIBS quadtune::certify quadtune::problem nlohmann_json::nlohmann_json)
quadtune_add_test(certify_quadratic_test SOURCES quadratic_test.cc
  LIBS quadtune::certify quadtune::problem nlohmann_json::nlohmann_json)
quadtune_add_test(certify_goal_test SOURCES goal_test.cc LIBS quadtune::certify quadtune::problem)
quadtune_add_test(certify_run_record_bytes_test SOURCES run_record_bytes_test.cc LIBS quadtune::certify quadtune::test_utils)
