add_executable(bench_kernels kernels_bench.cpp)
target_link_libraries(bench_kernels PRIVATE hopper_dem benchmark::benchmark)
target_include_directories(bench_kernels PRIVATE ${PROJECT_SOURCE_DIR}/dem/src)

add_executable(bench_service service_bench.cpp)
target_link_libraries(bench_service PRIVATE hopper_proto CLI11::CLI11)
target_compile_definitions(bench_service PRIVATE HOPPER_SERVER_BINARY="$<TARGET_FILE:hopper-server>")
add_dependencies(bench_service hopper-server)

add_executable(bench_chaos_soak chaos_soak.cpp)
target_link_libraries(bench_chaos_soak PRIVATE hopper_store hopper_client_lib CLI11::CLI11)
target_compile_definitions(bench_chaos_soak PRIVATE HOPPER_SERVER_BINARY="$<TARGET_FILE:hopper-server>"
  HOPPER_WORKER_BINARY="$<TARGET_FILE:hopper-worker>")
add_dependencies(bench_chaos_soak hopper-server hopper-worker)

add_executable(bench_checkpoint_cost checkpoint_cost.cpp)
target_link_libraries(bench_checkpoint_cost PRIVATE hopper_client_lib CLI11::CLI11)
