add_library(hopper_client_lib scene_file.cpp run_command.cpp sweep_file.cpp
  service_commands.cpp child_process.cpp demo_command.cpp
  watch_display.cpp fit_command.cpp plot_command.cpp predict_command.cpp tradeoff_command.cpp
  export_command.cpp)
target_include_directories(hopper_client_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hopper_client_lib PUBLIC hopper_dem hopper_analysis hopper_proto hopper_plot hopper_text yaml-cpp
  nlohmann_json::nlohmann_json)

add_executable(hopper main.cpp)
target_link_libraries(hopper PRIVATE hopper_client_lib CLI11::CLI11)
