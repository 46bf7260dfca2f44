# SPDX-License-Identifier: MIT
# J1939: the codec against hand-worked bytes, the sender on an injected bus.
add_executable(test_j1939 test_j1939_codec.cpp test_j1939_sender.cpp test_j1939_merit.cpp)
target_link_libraries(test_j1939 PRIVATE att_io att_test_support GTest::gtest_main att_warnings)
gtest_discover_tests(test_j1939 DISCOVERY_TIMEOUT 30 PROPERTIES LABELS "j1939;io")
