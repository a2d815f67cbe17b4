// The one error type of configuration loading: it names where in which file the
// offending key sits, so users fix the input without reading code.
#pragma once

#include <stdexcept>
#include <string>

namespace dst::sweep {

// A position in a source. line/column are 1-based; 0 means "the whole file"
// (e.g. it cannot be opened), and then what() leaves them out.
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
};

struct ConfigError : std::runtime_error {
  ConfigError(SourceLocation where, std::string key_path, std::string message_text);

  std::string file;
  int line;
  int column;
  std::string key;      // dotted key path, e.g. "friction.fcl"; "yaml" for syntax errors
  std::string message;  // the text after "key: "
  // what() = "file:line:col: key: message"
};

}  // namespace dst::sweep
