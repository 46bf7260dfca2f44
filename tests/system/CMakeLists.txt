# System layer: the units and the installed layout.
add_test(NAME systemd_units_verify
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/systemd_verify.sh ${PROJECT_BINARY_DIR}/systemd
          $<TARGET_FILE:attituded>)
