# tests/daemon: the daemon's I/O library (unit, in-process) and, below, integration
# tests against the real attituded binary.

# --- unit tests of att_io (test_io) -------------------------------------------------
add_executable(test_io
  test_snapshot.cpp
  test_can_frames.cpp
  test_can_sender.cpp
  test_command.cpp
  test_socket_server.cpp)
target_link_libraries(test_io PRIVATE att_io GTest::gtest_main att_warnings)
target_compile_definitions(test_io PRIVATE
  ATT_DBC_FILE="${PROJECT_SOURCE_DIR}/proto/attituded.dbc"
  ATT_PROTO_DOC="${PROJECT_SOURCE_DIR}/proto/socket-protocol.md"
  ATT_PROJECT_VERSION="${PROJECT_VERSION}")
gtest_discover_tests(test_io DISCOVERY_TIMEOUT 30 PROPERTIES LABELS io)

# --- integration tests (attituded binary) ---------------------------------------------
