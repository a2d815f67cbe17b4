file(GLOB DST_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dst ${DST_APP_SOURCES})
target_link_libraries(dst PRIVATE dst_engine dst_sweep dst_fitter CLI11::CLI11 fmt::fmt
                                  nlohmann_json::nlohmann_json benchmark::benchmark)
set_target_properties(dst PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
