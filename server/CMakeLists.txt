# The store links neither the solver nor the fits: their rules come in through ResultRules.
add_library(hopper_store sqlite.cpp store_migrations.cpp job_store.cpp)
target_include_directories(hopper_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hopper_store PUBLIC hopper_wire_core SQLite::SQLite3 PRIVATE hopper_text)

add_library(hopper_result_rules solver_result_rules.cpp)
target_link_libraries(hopper_result_rules PUBLIC hopper_store PRIVATE hopper_proto hopper_analysis)

add_library(hopper_service tokens.cpp service.cpp store_health.cpp)
target_include_directories(hopper_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hopper_service PUBLIC hopper_store hopper_result_rules hopper_proto spdlog::spdlog PRIVATE hopper_text)

add_executable(hopper-server main.cpp port_holder.cpp malformed_request.cpp)
target_link_libraries(hopper-server PRIVATE hopper_service gRPC::grpc++_reflection CLI11::CLI11)

# The dashboard's page, script and login form, embedded into the server at build time.
set(dashboard_assets index.html dashboard.js login.html)
set(dashboard_assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/dashboard_assets.cpp)
list(TRANSFORM dashboard_assets PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/ OUTPUT_VARIABLE dashboard_asset_paths)
string(REPLACE ";" "|" dashboard_asset_arguments "${dashboard_asset_paths}")  # one shell word
add_custom_command(OUTPUT ${dashboard_assets_cpp}
  COMMAND ${CMAKE_COMMAND} -D OUTPUT=${dashboard_assets_cpp} -D INPUTS=${dashboard_asset_arguments}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/embed.cmake
  VERBATIM
  DEPENDS ${dashboard_asset_paths} ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/embed.cmake
  COMMENT "Embedding the dashboard's page")
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
add_library(hopper_dashboard dashboard.cpp ${dashboard_assets_cpp})
target_include_directories(hopper_dashboard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hopper_dashboard PUBLIC hopper_proto gRPC::grpc++ PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json hopper_plot hopper_text
  spdlog::spdlog)
target_link_libraries(hopper-server PRIVATE hopper_dashboard)
