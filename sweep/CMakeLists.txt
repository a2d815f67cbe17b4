# Configuration loading (YAML + schema), protocol families, run identity, the
# make-style cache and the local/Slurm backends.
file(GLOB DST_SWEEP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)

# The JSON schemas are compiled in: the binary must validate without a source tree.
file(GLOB DST_SCHEMA_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/schemas/*.schema.json)
set(DST_SCHEMA_CPP ${CMAKE_BINARY_DIR}/generated/dst/embedded_schemas.cpp)
add_custom_command(
  OUTPUT ${DST_SCHEMA_CPP}
  COMMAND ${CMAKE_COMMAND} -DSCHEMA_DIR=${CMAKE_SOURCE_DIR}/schemas -DOUT=${DST_SCHEMA_CPP}
          -P ${CMAKE_SOURCE_DIR}/cmake/embed_schemas.cmake
  DEPENDS ${DST_SCHEMA_FILES} ${CMAKE_SOURCE_DIR}/cmake/embed_schemas.cmake
  COMMENT "Embedding schemas/*.schema.json"
  VERBATIM)

add_library(dst_sweep STATIC ${DST_SWEEP_SOURCES} ${DST_SCHEMA_CPP})
target_include_directories(dst_sweep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Internal headers (run trees, identity, schema validation, ...) sit beside the
# sources; the generated schema table includes embedded_schemas.hpp from there.
target_include_directories(dst_sweep PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
add_dependencies(dst_sweep dst_version_header)
target_link_libraries(dst_sweep PUBLIC dst_common dst_engine yaml-cpp nlohmann_json::nlohmann_json fmt::fmt)

add_subdirectory(tests)
