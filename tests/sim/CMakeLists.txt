quadtune_add_test(sim_integrator_test SOURCES integrator_test.cc LIBS quadtune::sim)
quadtune_add_test(sim_simulate_test SOURCES simulate_test.cc LIBS quadtune::sim quadtune::control)
quadtune_add_test(sim_paper_run_test SOURCES paper_run_test.cc LIBS quadtune::sim quadtune::cost)
quadtune_add_test(sim_closed_loop_test SOURCES closed_loop_test.cc LIBS quadtune::sim)
quadtune_add_test(sim_allocation_test SOURCES allocation_test.cc
  LIBS quadtune::sim quadtune::control quadtune::test_utils)
quadtune_add_test(sim_actuation_test SOURCES actuation_test.cc LIBS quadtune::sim quadtune::control)
