# The stress and guarantee use cases (src/app) on short hover problems: planted classes whose
# outcome is known, determinism across thread counts, replay of the worst member, and the
# falsifier against random sampling.
quadtune_add_test(app_assurance_test SOURCES assurance_test.cc
  LIBS quadtune::app nlohmann_json::nlohmann_json)
quadtune_add_test(app_certify_map_test SOURCES certify_map_test.cc LIBS quadtune::app)
quadtune_add_test(app_tune_analysis_test SOURCES tune_analysis_test.cc LIBS quadtune::app)
quadtune_add_test(app_diagnose_test SOURCES diagnose_test.cc LIBS quadtune::app)
quadtune_add_test(app_init_test SOURCES init_test.cc LIBS quadtune::app)
quadtune_add_test(app_work_test SOURCES work_test.cc LIBS quadtune::app)
