add_library(hopper_analysis
  src/discharge_rate.cpp
  src/beverloo.cpp
  src/statistics.cpp)
target_include_directories(hopper_analysis PUBLIC include)
target_link_libraries(hopper_analysis PRIVATE Eigen3::Eigen)

if(HOPPER_BUILD_TESTS)
  add_executable(analysis_unit_tests
    ${CMAKE_CURRENT_SOURCE_DIR}/../tests/unit/analysis_discharge_rate_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/../tests/unit/analysis_beverloo_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/../tests/unit/analysis_statistics_test.cpp)
  target_link_libraries(analysis_unit_tests PRIVATE hopper_analysis GTest::gtest_main)
  include(GoogleTest)
  gtest_discover_tests(analysis_unit_tests PROPERTIES LABELS unit)
endif()
