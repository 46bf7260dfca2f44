# SPDX-License-Identifier: MIT
# libFuzzer targets (clang only): every parser of outside input. Configure with
#   CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -DATT_FUZZ=ON
# (tools/ci/fuzz.sh does it and runs each target for a bounded time). ATT_FUZZ
# instruments the whole project (-fsanitize=fuzzer-no-link,address,undefined, see the
# top-level CMakeLists.txt); the targets below add the libFuzzer driver.
if(NOT ATT_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ATT_FUZZ needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}")
endif()
if(NOT TARGET nlohmann_json::nlohmann_json)
  find_package(nlohmann_json 3.11 REQUIRED)
endif()

# name -> libraries it needs
set(ATT_FUZZ_TARGETS command config tempcal csv dbc socket_server)
set(ATT_FUZZ_LIBS_command att_io)
set(ATT_FUZZ_LIBS_config att_config)
set(ATT_FUZZ_LIBS_tempcal att_config)
set(ATT_FUZZ_LIBS_csv att_config)
set(ATT_FUZZ_LIBS_dbc att_test_support)
set(ATT_FUZZ_LIBS_socket_server att_io)

add_custom_target(fuzz_all)
foreach(t ${ATT_FUZZ_TARGETS})
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE ${ATT_FUZZ_LIBS_${t}} att_warnings)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_all fuzz_${t})
endforeach()

# The shipped config seeds the config target from etc/attituded.toml itself (a copy in
# the corpus would go stale), in a seed folder of the build beside the corpus.
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/seed)
foreach(t ${ATT_FUZZ_TARGETS})
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/seed/${t})
endforeach()
configure_file(${PROJECT_SOURCE_DIR}/etc/attituded.toml
               ${CMAKE_CURRENT_BINARY_DIR}/seed/config/etc_attituded.toml COPYONLY)

# With the tests: each target replays its seed corpus once (a quick regression check).
if(ATT_BUILD_TESTS)
  foreach(t ${ATT_FUZZ_TARGETS})
    add_test(NAME fuzz_${t}_corpus
      COMMAND fuzz_${t} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t}
              ${CMAKE_CURRENT_BINARY_DIR}/seed/${t})
    set_tests_properties(fuzz_${t}_corpus PROPERTIES LABELS fuzz)
  endforeach()
endif()
