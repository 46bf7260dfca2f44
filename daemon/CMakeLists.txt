# core: the pure estimator (no files, sockets, clocks or threads).
add_subdirectory(core)
# config: TOML config, tempcal files and CSV I/O shared by attituded and attitudectl.
add_subdirectory(config)
# io: CAN encoder, Unix socket server, hand-off (attituded's I/O side).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/io/CMakeLists.txt)
  add_subdirectory(io)
endif()
# attituded: the daemon itself.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/attituded/CMakeLists.txt)
  add_subdirectory(attituded)
endif()
