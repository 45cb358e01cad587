add_library(hopper_analysis
  src/discharge_rate.cpp
  src/levenberg_marquardt.cpp
  src/beverloo.cpp
  src/modified_beverloo.cpp
  src/critical_angle.cpp
  src/sweep_fit.cpp
  src/prediction.cpp
  src/tradeoff.cpp
  src/statistics.cpp
  src/replicates.cpp)
target_include_directories(hopper_analysis PUBLIC include PRIVATE src)
target_link_libraries(hopper_analysis PRIVATE Eigen3::Eigen hopper_text)
