quadtune_add_test(cost_metrics_test SOURCES metrics_test.cc LIBS quadtune::cost)
