add_executable(bench_kernels kernels_bench.cpp)
target_link_libraries(bench_kernels PRIVATE hopper_dem benchmark::benchmark)
target_include_directories(bench_kernels PRIVATE ${PROJECT_SOURCE_DIR}/dem/src)
