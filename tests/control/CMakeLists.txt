quadtune_add_test(control_dual_test SOURCES dual_test.cc LIBS quadtune::control)
quadtune_add_test(control_dob_dsc_identities_test SOURCES dob_dsc_identities_test.cc LIBS quadtune::control)
quadtune_add_test(control_dob_dsc_controller_test SOURCES dob_dsc_controller_test.cc LIBS quadtune::control quadtune::sim)
quadtune_add_test(control_dob_dsc_closed_loop_test SOURCES dob_dsc_closed_loop_test.cc LIBS quadtune::control quadtune::sim)
