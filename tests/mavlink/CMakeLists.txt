# SPDX-License-Identifier: MIT
# MAVLink: the codec's frames decoded by an independent implementation (node-mavlink).
add_executable(mavlink_emit mavlink_emit.cpp)
target_link_libraries(mavlink_emit PRIVATE att_io att_warnings)
add_test(NAME mavlink_decode_node
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/npm/with-decoders.sh ${CMAKE_BINARY_DIR}/npm
          node ${CMAKE_CURRENT_SOURCE_DIR}/decode.js $<TARGET_FILE:mavlink_emit>)
set_tests_properties(mavlink_decode_node PROPERTIES LABELS "mavlink;io" SKIP_RETURN_CODE 77
  TIMEOUT 300)

add_executable(test_mavlink test_mavlink_codec.cpp test_mavlink_sender.cpp test_mavlink_values.cpp)
target_link_libraries(test_mavlink PRIVATE att_io att_test_support GTest::gtest_main att_warnings)
gtest_discover_tests(test_mavlink DISCOVERY_TIMEOUT 30 PROPERTIES LABELS "mavlink;io")

# The daemon on its simulator, its datagrams decoded by node-mavlink (listen.js).
add_test(NAME mavlink_daemon
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/npm/with-decoders.sh ${CMAKE_BINARY_DIR}/npm
          python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_mavlink_daemon.py -v)
set_tests_properties(mavlink_daemon PROPERTIES LABELS "mavlink;integration" SKIP_RETURN_CODE 77
  TIMEOUT 300
  ENVIRONMENT "ATTITUDED=$<TARGET_FILE:attituded>;ATTITUDECTL=$<TARGET_FILE:attitudectl>;PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${PROJECT_SOURCE_DIR}/tests/daemon/integration;LISTEN_JS=${CMAKE_CURRENT_SOURCE_DIR}/listen.js")
