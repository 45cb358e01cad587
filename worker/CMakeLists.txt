add_library(hopper_worker_lib lease_loop.cpp lease_client.cpp)
target_include_directories(hopper_worker_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hopper_worker_lib PUBLIC hopper_proto hopper_dem PRIVATE hopper_analysis spdlog::spdlog)

add_executable(hopper-worker main.cpp)
target_link_libraries(hopper-worker PRIVATE hopper_worker_lib spdlog::spdlog CLI11::CLI11)
