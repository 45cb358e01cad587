cmake_minimum_required(VERSION 3.25)
project(hopper VERSION 0.3.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HOPPER_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HOPPER_BUILD_TESTS "Build the test suite" ON)
option(HOPPER_BUILD_BENCH "Build the benchmarks" ON)
option(HOPPER_FUZZ "Build the libFuzzer targets (clang only; tests/fuzz)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(HOPPER_SANITIZE)
  # GCC leaves float-cast-overflow out of `undefined` (clang, in the fuzz preset, has it): a double
  # beyond an integer's range cast to it is undefined, as a run blowing up can produce.
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()
if(HOPPER_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HOPPER_FUZZ needs clang (libFuzzer); configure with the `fuzz` preset")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(spdlog REQUIRED)
find_package(OpenMP REQUIRED)

if(HOPPER_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
endif()

add_subdirectory(text)
add_subdirectory(dem)
add_subdirectory(analysis)
add_subdirectory(proto)
add_subdirectory(server)
add_subdirectory(worker)
add_subdirectory(plot)
add_subdirectory(client)
add_subdirectory(python)

# `cmake --install build/release --prefix /usr/local`: the programs, the systemd units (where
# systemd looks under the prefix), the Slurm scripts, the tokens example and the shipped scenes;
# deploy/README.md and the container copy these, never build outputs.
include(GNUInstallDirs)
install(TARGETS hopper hopper-server hopper-worker RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES deploy/systemd/hopper-server.service deploy/systemd/hopper-worker@.service
        DESTINATION lib/systemd/system)
install(PROGRAMS deploy/slurm/hopper-workers.sbatch deploy/slurm/single-node-cluster
        DESTINATION ${CMAKE_INSTALL_DATADIR}/hopper/slurm)
install(FILES deploy/tokens.example DESTINATION ${CMAKE_INSTALL_DATADIR}/hopper)
install(DIRECTORY scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hopper/scenes)

if(HOPPER_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(HOPPER_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
if(HOPPER_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
