# SPDX-License-Identifier: MIT
# Golden regression files (gpsd's .log -> .chk): a fixed input through the daemon's code,
# every byte it publishes compared with the committed capture. check.sh says how to
# regenerate them when a change of results is meant.
add_executable(golden_capture golden_capture.cpp)
target_include_directories(golden_capture PRIVATE ${PROJECT_SOURCE_DIR}/tools/broad_eval)
target_link_libraries(golden_capture PRIVATE att_config att_broad att_warnings)
# Double rounding is the build machine's: a cross build's libm may differ in the last bit.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME golden_outputs
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check.sh $<TARGET_FILE:golden_capture> outputs)
  set_tests_properties(golden_outputs PROPERTIES LABELS "golden" TIMEOUT 120)
  add_test(NAME golden_broad
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check.sh $<TARGET_FILE:golden_capture> broad)
  set_tests_properties(golden_broad PROPERTIES LABELS "golden" TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()
