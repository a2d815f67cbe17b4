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
  DEPENDS ${DST_SCHEMA_FILES} ${CMAKE_SOURCE_DIR}/cmake/embed_schemas.cmake ${CMAKE_SOURCE_DIR}/cmake/write_if_changed.cmake
  COMMENT "Embedding schemas/*.schema.json"
  VERBATIM)

# The code version of `dst fit` and `dst predict`, which dst make's fit and predict
# targets are keyed on (sweep/src/fitter_source.hpp): what can change a fit's or a
# prediction's numbers or file. In: the fitter library (fitter/src, fitter/include),
# the shared protocol vocabulary it includes (common/include) and the two commands'
# implementation (app/cmd_fit.cpp). Out: the dst binary's bytes (another compiler or
# a rebuild of the same sources is the same fitter), dst/version.hpp (the fit records
# git describe as provenance; keying on it would refit on every commit), app/main.cpp
# and app/commands.hpp (dispatch), sweep's files.cpp (writes the bytes it is given).
# Computed at build time, so editing any of these files updates the hash.
file(GLOB_RECURSE DST_FITTER_VERSION_SOURCES CONFIGURE_DEPENDS RELATIVE ${CMAKE_SOURCE_DIR}
     ${CMAKE_SOURCE_DIR}/fitter/src/* ${CMAKE_SOURCE_DIR}/fitter/include/*
     ${CMAKE_SOURCE_DIR}/common/include/*)
list(APPEND DST_FITTER_VERSION_SOURCES app/cmd_fit.cpp)
list(TRANSFORM DST_FITTER_VERSION_SOURCES PREPEND ${CMAKE_SOURCE_DIR}/ OUTPUT_VARIABLE DST_FITTER_VERSION_PATHS)
string(REPLACE ";" "|" DST_FITTER_VERSION_LIST "${DST_FITTER_VERSION_SOURCES}")
set(DST_FITTER_SOURCE_CPP ${CMAKE_BINARY_DIR}/generated/dst/fitter_source.cpp)
add_custom_command(
  OUTPUT ${DST_FITTER_SOURCE_CPP}
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} "-DFILES=${DST_FITTER_VERSION_LIST}" -DOUT=${DST_FITTER_SOURCE_CPP}
          -P ${CMAKE_SOURCE_DIR}/cmake/fitter_source_hash.cmake
  DEPENDS ${DST_FITTER_VERSION_PATHS} ${CMAKE_SOURCE_DIR}/cmake/fitter_source_hash.cmake ${CMAKE_SOURCE_DIR}/cmake/write_if_changed.cmake
  COMMENT "Hashing the fitter's sources"
  VERBATIM)

add_library(dst_sweep STATIC ${DST_SWEEP_SOURCES} ${DST_SCHEMA_CPP} ${DST_FITTER_SOURCE_CPP})
target_include_directories(dst_sweep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Internal headers (run trees, identity, schema validation, ...) sit beside the
# sources; the generated schema table and fitter hash include their headers from there.
target_include_directories(dst_sweep PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
add_dependencies(dst_sweep dst_version_header)
target_link_libraries(dst_sweep PUBLIC dst_common dst_engine yaml-cpp nlohmann_json::nlohmann_json fmt::fmt)

add_subdirectory(tests)
