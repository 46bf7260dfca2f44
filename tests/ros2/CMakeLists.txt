# SPDX-License-Identifier: MIT
# ROS 2 over DDS: the pure frame conversions against closed forms, and the real daemon
# received by an independent DDS implementation, eProsima Fast DDS, with types that
# fastddsgen generates from the test's own IDL (neither ours nor Cyclone's).
add_executable(test_ros2_frames test_ros2_frames.cpp)
target_link_libraries(test_ros2_frames PRIVATE att_io GTest::gtest_main att_warnings)
gtest_discover_tests(test_ros2_frames DISCOVERY_TIMEOUT 30 PROPERTIES LABELS "ros2;io")

# Fast DDS and fastddsgen come with tools/deps.sh test. A tree configured without them
# (a package or analysis build) gets a test that fails saying so, never a silent skip.
find_package(fastrtps 2.9 QUIET)
find_program(FASTDDSGEN fastddsgen)
if(NOT fastrtps_FOUND OR NOT FASTDDSGEN)
  add_test(NAME ros2_fastdds_daemon COMMAND sh -c
    "echo 'Fast DDS (libfastrtps-dev) or fastddsgen missing: run tools/deps.sh test' >&2; exit 1")
  return()
endif()
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/fastdds_types)
set(_gen_files ${_gen}/ros2_imu_test.cxx ${_gen}/ros2_imu_test.h
    ${_gen}/ros2_imu_testPubSubTypes.cxx ${_gen}/ros2_imu_testPubSubTypes.h)
add_custom_command(OUTPUT ${_gen_files}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}
  COMMAND ${FASTDDSGEN} -typeros2 -replace -d ${_gen} ${CMAKE_CURRENT_SOURCE_DIR}/ros2_imu_test.idl
  DEPENDS ros2_imu_test.idl VERBATIM)
# Generated code: built without our warning flags.
add_executable(fastdds_listen fastdds_listen.cpp ${_gen}/ros2_imu_test.cxx
               ${_gen}/ros2_imu_testPubSubTypes.cxx)
target_include_directories(fastdds_listen SYSTEM PRIVATE ${_gen})
target_link_libraries(fastdds_listen PRIVATE fastrtps fastcdr)

# The daemon and the subscriber inside a private network namespace (netns.sh): DDS discovers by
# multicast, which never leaves it.
add_test(NAME ros2_fastdds_daemon
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns.sh
          python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_ros2_daemon.py -v)
set_tests_properties(ros2_fastdds_daemon PROPERTIES LABELS "ros2;integration" SKIP_RETURN_CODE 77
  TIMEOUT 300
  ENVIRONMENT "ATTITUDED=$<TARGET_FILE:attituded>;ATTITUDECTL=$<TARGET_FILE:attitudectl>;PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${PROJECT_SOURCE_DIR}/tests/daemon/integration;FASTDDS_LISTEN=$<TARGET_FILE:fastdds_listen>")
