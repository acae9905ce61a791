# The uncertainty class (src/assure): the scenario-approach sample size, member draws, members
# applied to scenarios, margins, and the `uncertainty:` section of problem files.
quadtune_add_test(assure_uncertainty_test SOURCES uncertainty_test.cc
  LIBS quadtune::assure quadtune::problem)
