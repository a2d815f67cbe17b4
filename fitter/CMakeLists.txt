# The fitter: reads tables (CSV), knows no engine.
file(GLOB DST_FITTER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dst_fitter STATIC ${DST_FITTER_SOURCES})
target_include_directories(dst_fitter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dst_fitter PUBLIC dst_common Ceres::ceres nlohmann_json::nlohmann_json fmt::fmt)

add_subdirectory(tests)
