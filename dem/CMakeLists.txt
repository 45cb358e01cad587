add_library(hopper_dem
  src/scene.cpp
  src/time_step.cpp
  src/fill.cpp
  src/hopper_geometry.cpp
  src/neighbor_list.cpp
  src/system.cpp
  src/simulation.cpp
  src/vtk.cpp
  src/memory.cpp
)
target_include_directories(hopper_dem PUBLIC include PRIVATE src)
target_compile_features(hopper_dem PUBLIC cxx_std_20)
