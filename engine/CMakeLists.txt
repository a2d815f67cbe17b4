# The simulation engine: a library the CLI, the sweep runner's workers and the tests link.
file(GLOB DST_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dst_engine STATIC ${DST_ENGINE_SOURCES})
add_dependencies(dst_engine dst_version_header)
target_include_directories(dst_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                             ${CMAKE_BINARY_DIR}/generated)
target_include_directories(dst_engine SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(dst_engine PUBLIC fmt::fmt PRIVATE ${HDF5_C_LIBRARIES} nlohmann_json::nlohmann_json)
target_compile_definitions(dst_engine PRIVATE ${HDF5_DEFINITIONS})
if(DST_NATIVE)
  target_compile_options(dst_engine PRIVATE -march=native)
endif()
# -fno-math-errno lets sqrt vectorise (errno is never read); the hot loop needs -O3.
target_compile_options(dst_engine PRIVATE -O3 -fno-math-errno -fno-trapping-math)
# A switch over an enum must name every value: a new friction rule (or wall
# motion, integrator) does not build until each dispatch handles it.
target_compile_options(dst_engine PRIVATE -Werror=switch)
if(DST_OPENMP AND OpenMP_CXX_FOUND)
  target_link_libraries(dst_engine PUBLIC OpenMP::OpenMP_CXX)
  target_compile_definitions(dst_engine PUBLIC DST_HAVE_OPENMP=1)
endif()

add_subdirectory(tests)
