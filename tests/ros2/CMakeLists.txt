# SPDX-License-Identifier: MIT
# ROS 2 over DDS: the pure frame conversions against closed forms.
add_executable(test_ros2_frames test_ros2_frames.cpp)
target_link_libraries(test_ros2_frames PRIVATE att_ros2 GTest::gtest_main att_warnings)
gtest_discover_tests(test_ros2_frames DISCOVERY_TIMEOUT 30 PROPERTIES LABELS "ros2;io")
