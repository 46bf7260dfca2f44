# SPDX-License-Identifier: MIT
# att_io: attituded's I/O side (hand-off, the outputs and their registry, each output
# parsing its own config section with att_files' TOML reader). Runs on the daemon's I/O
# thread; the RT loop only touches snapshot.hpp.
if(NOT TARGET nlohmann_json::nlohmann_json)
  find_package(nlohmann_json 3.11 REQUIRED)
endif()
# libsystemd: the socket output takes systemd's listening socket (sd_listen_fds).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

add_library(att_io STATIC
  snapshot.cpp
  output.cpp
  json_encode.cpp
  rate_gate.cpp
  can_frames.cpp
  can_sender.cpp
  mavlink_codec.cpp
  mavlink_sender.cpp
  j1939_codec.cpp
  j1939_link.cpp
  j1939_sender.cpp
  nmea2000_codec.cpp
  nmea2000_sender.cpp
  command.cpp
  socket_server.cpp
  output_registry.cpp)
# flag_names.hpp names the drivers' flag bits too (drivers/sensor_flags.hpp, header only).
target_include_directories(att_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(att_io
  PUBLIC att_core att_files nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::SYSTEMD att_warnings)
target_compile_definitions(att_io PRIVATE ATT_RELEASE="${PROJECT_VERSION}")
set_target_properties(att_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
