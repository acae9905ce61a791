add_library(quadtune_test_utils STATIC paper_problem.cc)
add_library(quadtune::test_utils ALIAS quadtune_test_utils)
target_include_directories(quadtune_test_utils PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(quadtune_test_utils PUBLIC quadtune::cost GTest::gtest)
