add_library(att_config STATIC config.cpp toml_reader.cpp tempcal_file.cpp csv.cpp replay.cpp text_file.cpp)
target_include_directories(att_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(att_config PUBLIC att_core tomlplusplus::tomlplusplus PRIVATE att_warnings)
set_target_properties(att_config PROPERTIES POSITION_INDEPENDENT_CODE ON)
