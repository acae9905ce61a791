add_library(quadtune_control STATIC controller.cc controller_spec.cc dob_dsc_controller.cc
            rb_smc_controller.cc)
add_library(quadtune::control ALIAS quadtune_control)
target_link_libraries(quadtune_control PUBLIC quadtune::scenario)
