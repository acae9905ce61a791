# Google Benchmark suite (never timed tests). Build in Release and run:
#   cmake --preset release && cmake --build --preset release --target quadtune_bench
#   ./build/release/tests/bench/quadtune_bench --benchmark_out=bench.json --benchmark_out_format=json
find_package(benchmark REQUIRED)
add_executable(quadtune_bench simulation_bench.cc)
target_link_libraries(quadtune_bench PRIVATE quadtune::cost quadtune::test_utils benchmark::benchmark)
add_executable(quadtune_tune_bench tune_bench.cc)
target_link_libraries(quadtune_tune_bench PRIVATE quadtune::problem quadtune::tune benchmark::benchmark)
add_executable(quadtune_assurance_bench assurance_bench.cc)
target_link_libraries(quadtune_assurance_bench PRIVATE quadtune::app benchmark::benchmark)
