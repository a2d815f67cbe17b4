# Configuration loading (YAML + schema), protocol families, run identity, the
# make-style cache and the local/Slurm backends.
file(GLOB DST_SWEEP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dst_sweep STATIC ${DST_SWEEP_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/placeholder.cpp)
target_include_directories(dst_sweep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dst_sweep PUBLIC dst_engine yaml-cpp nlohmann_json::nlohmann_json fmt::fmt)
