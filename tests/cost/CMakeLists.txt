quadtune_add_test(cost_metrics_test SOURCES metrics_test.cc LIBS quadtune::cost)
quadtune_add_test(cost_outcome_bytes_test SOURCES outcome_bytes_test.cc LIBS quadtune::cost quadtune::control quadtune::test_utils)
quadtune_add_test(cost_frequency_response_test SOURCES frequency_response_test.cc LIBS quadtune::cost quadtune::problem)
