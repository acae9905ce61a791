# End-to-end tests of the quadtune binary (QUADTUNE_BIN). quadtune_process.h is shared with
# tests/problem (the bad-input corpus).
quadtune_add_test(integration_cli_test SOURCES cli_test.cc
  LIBS quadtune::problem nlohmann_json::nlohmann_json LABELS integration)
target_compile_definitions(integration_cli_test PRIVATE
  QUADTUNE_EXPECTED_VERSION="${PROJECT_VERSION}"
  QUADTUNE_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET quadtune)
  # In case QUADTUNE_BIN is not in the environment (see quadtune_process.h).
  add_dependencies(integration_cli_test quadtune)
  target_compile_definitions(integration_cli_test PRIVATE QUADTUNE_TEST_BIN="$<TARGET_FILE:quadtune>")
endif()
quadtune_add_test(integration_assurance_cli_test SOURCES assurance_cli_test.cc
  LIBS quadtune::assure nlohmann_json::nlohmann_json LABELS integration)
if(TARGET quadtune)
  add_dependencies(integration_assurance_cli_test quadtune)
  target_compile_definitions(integration_assurance_cli_test PRIVATE QUADTUNE_TEST_BIN="$<TARGET_FILE:quadtune>")
endif()
quadtune_add_test(integration_tuning_cli_test SOURCES tuning_cli_test.cc
  LIBS nlohmann_json::nlohmann_json LABELS integration)
if(TARGET quadtune)
  add_dependencies(integration_tuning_cli_test quadtune)
  target_compile_definitions(integration_tuning_cli_test PRIVATE QUADTUNE_TEST_BIN="$<TARGET_FILE:quadtune>"
    QUADTUNE_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# The ideal plant's bytes are locked (tests/data/golden/ideal): the rotor chain must not move them.
if(TARGET quadtune)
  add_test(NAME integration.ideal_plant_golden
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ideal_plant_golden.sh $<TARGET_FILE:quadtune> ${PROJECT_SOURCE_DIR})
  set_tests_properties(integration.ideal_plant_golden PROPERTIES LABELS integration TIMEOUT 300)
endif()
quadtune_add_test(integration_quadratic_cli_test SOURCES quadratic_cli_test.cc
  LIBS nlohmann_json::nlohmann_json LABELS integration)
if(TARGET quadtune)
  add_dependencies(integration_quadratic_cli_test quadtune)
  target_compile_definitions(integration_quadratic_cli_test PRIVATE QUADTUNE_TEST_BIN="$<TARGET_FILE:quadtune>"
    QUADTUNE_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
quadtune_add_test(integration_new_airframe_cli_test SOURCES new_airframe_cli_test.cc
  LIBS nlohmann_json::nlohmann_json LABELS integration)
if(TARGET quadtune)
  add_dependencies(integration_new_airframe_cli_test quadtune)
  target_compile_definitions(integration_new_airframe_cli_test PRIVATE QUADTUNE_TEST_BIN="$<TARGET_FILE:quadtune>"
    QUADTUNE_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# quadtune under mpirun (issue 20): only in the MPI build, where mpirun is known.
if(QUADTUNE_MPI AND TARGET quadtune)
  quadtune_add_test(integration_mpi_cli_test SOURCES mpi_cli_test.cc
    LIBS nlohmann_json::nlohmann_json LABELS integration)
  add_dependencies(integration_mpi_cli_test quadtune)
  target_compile_definitions(integration_mpi_cli_test PRIVATE QUADTUNE_TEST_BIN="$<TARGET_FILE:quadtune>"
    QUADTUNE_TEST_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
