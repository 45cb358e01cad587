add_library(hopper_dem
  src/scene_schema.cpp src/scene_parse.cpp src/scene_rules.cpp src/scene_physics.cpp
  src/time_step.cpp
  src/fill.cpp
  src/hopper_geometry.cpp
  src/neighbor_list.cpp
  src/system.cpp
  src/simulation.cpp
  src/vtk.cpp
  src/memory.cpp
  src/version.cpp
  src/checkpoint_header.cpp
)
target_include_directories(hopper_dem PUBLIC include PRIVATE src)
target_compile_features(hopper_dem PUBLIC cxx_std_20)
target_compile_definitions(hopper_dem PRIVATE HOPPER_VERSION="${PROJECT_VERSION}")
# The source revision, looked up at every build (a commit does not re-run CMake).
set(revision_header ${CMAKE_CURRENT_BINARY_DIR}/generated/dem/source_revision.hpp)
add_custom_target(hopper_source_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${revision_header}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/source_revision.cmake
  BYPRODUCTS ${revision_header}
  COMMENT "Looking up the source revision")
add_dependencies(hopper_dem hopper_source_revision)
target_include_directories(hopper_dem PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
# Threads for one scene (SystemConfig::threads): OpenMP from the compiler's own runtime (libgomp).
# SLEEF's deterministic vector exponential for the wet pair kernel (src/block_exp.hpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SLEEF REQUIRED IMPORTED_TARGET sleef)
target_link_libraries(hopper_dem PUBLIC OpenMP::OpenMP_CXX PRIVATE hopper_text PkgConfig::SLEEF)
# The solver never reads errno nor traps on floating-point exceptions. Without errno a square root
# is one instruction, not a compare and a branch to libm; without traps the compiler may compute
# both sides of a select, which is what lets the contact law's loop run as vector code. Neither
# changes a value: no reassociation, no fused multiply-add (ISO C++ mode contracts nothing).
target_compile_options(hopper_dem PUBLIC -fno-math-errno -fno-trapping-math -ffp-contract=off)
