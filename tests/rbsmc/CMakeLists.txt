# RB-SMC, the paper's comparison controller (issue 6): the controller contract, run on both
# controllers; RB-SMC's own predictions; its problem-file form.
quadtune_add_test(rbsmc_contract_test SOURCES controller_contract_test.cc
                  LIBS quadtune::sim quadtune::control)
quadtune_add_test(rbsmc_controller_test SOURCES rb_smc_controller_test.cc
                  LIBS quadtune::cost quadtune::control)
quadtune_add_test(rbsmc_problem_test SOURCES rb_smc_problem_test.cc LIBS quadtune::problem)
# The problem-file test reads problems/: give it the source directory at compile time too (see
# tests/integration/quadtune_process.h for why the environment alone is not enough).
target_compile_definitions(rbsmc_problem_test PRIVATE
                           QUADTUNE_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
