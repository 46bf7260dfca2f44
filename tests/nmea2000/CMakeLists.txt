# SPDX-License-Identifier: MIT
# NMEA 2000: the sender's frames on a capturing bus, decoded by an independent
# implementation (canboatjs, canboat's PGN database).
add_executable(n2k_emit n2k_emit.cpp)
target_link_libraries(n2k_emit PRIVATE att_io att_test_support att_warnings)
add_test(NAME nmea2000_decode_canboat
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/npm/with-decoders.sh ${CMAKE_BINARY_DIR}/npm
          node ${CMAKE_CURRENT_SOURCE_DIR}/decode.js $<TARGET_FILE:n2k_emit>)
set_tests_properties(nmea2000_decode_canboat PROPERTIES LABELS "nmea2000;io" SKIP_RETURN_CODE 77
  TIMEOUT 300)
