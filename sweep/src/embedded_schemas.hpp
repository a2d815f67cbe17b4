// The JSON schemas of schemas/*.schema.json, compiled into the binary at build time
// (cmake/embed_schemas.cmake) so validation never depends on files at run time.
#pragma once

#include <string_view>
#include <vector>

namespace dst::sweep {

struct EmbeddedSchema {
  std::string_view name;  // file name, e.g. "run.schema.json"; also the $ref target
  std::string_view text;  // the JSON text
};

const std::vector<EmbeddedSchema>& EmbeddedSchemas();

}  // namespace dst::sweep
