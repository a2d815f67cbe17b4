file(GLOB DST_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dst ${DST_APP_SOURCES})
target_link_libraries(dst PRIVATE dst_engine dst_sweep dst_fitter CLI11::CLI11 fmt::fmt
                                  nlohmann_json::nlohmann_json benchmark::benchmark)
set_target_properties(dst PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# dst plot runs this script of the source tree it was configured from.
target_compile_definitions(dst PRIVATE DST_PLOT_SCRIPT="${CMAKE_SOURCE_DIR}/scripts/plot_run.py")
