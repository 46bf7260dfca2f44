# SPDX-License-Identifier: MIT
add_library(att_core STATIC
  src/mounting.cpp
  src/tempcal.cpp
  src/accel_cal.cpp
  src/mag_cal.cpp
  src/imu_correction.cpp
  src/rotation.cpp
  src/paper_filter.cpp
  src/complementary_filter.cpp
  src/filter.cpp
  src/heading.cpp
  src/pipeline.cpp
  src/uncertainty.cpp
  src/vibration.cpp)
target_include_directories(att_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(att_core PUBLIC Eigen3::Eigen PRIVATE att_warnings)
set_target_properties(att_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
