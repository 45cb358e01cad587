# libFuzzer targets for what the service reads from outside (docs/fuzzing.md). Built only in the
# `fuzz` preset (clang, HOPPER_FUZZ=ON), where every library carries the coverage instrumentation
# and ASan + UBSan; ctest runs each target briefly (label `fuzz`), the long runs are by hand.
set(HOPPER_FUZZ_SECONDS 30 CACHE STRING "How long ctest runs each fuzz target, in seconds")

# Seeds of the binary targets: every shipped scene and sweep, as the client would send them.
add_executable(fuzz_seed_writer seed_writer.cpp)
target_link_libraries(fuzz_seed_writer PRIVATE hopper_client_lib)
target_include_directories(fuzz_seed_writer PRIVATE ${PROJECT_SOURCE_DIR}/dem/src)
set(wire_seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds)
file(GLOB shipped_scenes CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/*.yaml)
add_custom_command(
  OUTPUT ${wire_seeds}/stamp
  COMMAND fuzz_seed_writer ${PROJECT_SOURCE_DIR}/scenes ${wire_seeds}
  COMMAND ${CMAKE_COMMAND} -E touch ${wire_seeds}/stamp
  DEPENDS fuzz_seed_writer ${shipped_scenes}
  COMMENT "fuzz seeds from scenes/")
add_custom_target(fuzz_targets ALL DEPENDS ${wire_seeds}/stamp)

function(hopper_fuzzer name)
  cmake_parse_arguments(FUZZER "" "" "LIBRARIES;SEEDS" ${ARGN})
  add_executable(${name}_fuzzer ${name}_fuzzer.cpp)
  target_link_libraries(${name}_fuzzer PRIVATE ${FUZZER_LIBRARIES})
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name}_fuzzer PRIVATE
    HOPPER_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
  add_dependencies(fuzz_targets ${name}_fuzzer)
  add_test(NAME fuzz.${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-fuzzer $<TARGET_FILE:${name}_fuzzer>
      ${CMAKE_CURRENT_BINARY_DIR}/work/${name} ${HOPPER_FUZZ_SECONDS} ${FUZZER_SEEDS})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz
    TIMEOUT 600)
endfunction()

set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
hopper_fuzzer(scene_text LIBRARIES hopper_client_lib
  SEEDS ${corpus}/scene_text ${PROJECT_SOURCE_DIR}/scenes)
hopper_fuzzer(sweep_text LIBRARIES hopper_client_lib
  SEEDS ${corpus}/sweep_text ${PROJECT_SOURCE_DIR}/scenes)
hopper_fuzzer(tokens LIBRARIES hopper_service SEEDS ${corpus}/tokens)
hopper_fuzzer(wire_scene LIBRARIES hopper_proto SEEDS ${wire_seeds}/scene)
hopper_fuzzer(wire_sweep LIBRARIES hopper_proto SEEDS ${wire_seeds}/sweep)
hopper_fuzzer(checkpoint LIBRARIES hopper_dem SEEDS ${wire_seeds}/checkpoint)
target_include_directories(checkpoint_fuzzer PRIVATE ${PROJECT_SOURCE_DIR}/dem/src)
