quadtune_add_test(scenario_sinusoid_test SOURCES sinusoid_test.cc LIBS quadtune::scenario)
quadtune_add_test(scenario_reference_test SOURCES reference_test.cc LIBS quadtune::scenario)
quadtune_add_test(scenario_disturbance_test SOURCES disturbance_test.cc LIBS quadtune::scenario)
quadtune_add_test(scenario_noise_test SOURCES noise_test.cc LIBS quadtune::scenario)
