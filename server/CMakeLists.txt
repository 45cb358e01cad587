add_library(hopper_store sqlite.cpp job_store.cpp)
target_include_directories(hopper_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hopper_store PUBLIC hopper_proto SQLite::SQLite3 PRIVATE hopper_analysis hopper_text)

add_library(hopper_service tokens.cpp service.cpp store_health.cpp)
target_include_directories(hopper_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hopper_service PUBLIC hopper_store hopper_proto spdlog::spdlog PRIVATE hopper_text)

add_executable(hopper-server main.cpp port_holder.cpp malformed_request.cpp)
target_link_libraries(hopper-server PRIVATE hopper_service gRPC::grpc++_reflection CLI11::CLI11)
