#include "dst/sweep/config_error.hpp"

#include <fmt/format.h>

namespace dst::sweep {

namespace {
std::string FormatConfigError(const SourceLocation& where, const std::string& key,
                              const std::string& message) {
  std::string prefix = where.line > 0 ? fmt::format("{}:{}:{}", where.file, where.line, where.column)
                                      : where.file;
  if (key.empty()) return fmt::format("{}: {}", prefix, message);
  return fmt::format("{}: {}: {}", prefix, key, message);
}
}  // namespace

ConfigError::ConfigError(SourceLocation where, std::string key_path, std::string message_text)
    : std::runtime_error(FormatConfigError(where, key_path, message_text)),
      file(std::move(where.file)),
      line(where.line),
      column(where.column),
      key(std::move(key_path)),
      message(std::move(message_text)) {}

}  // namespace dst::sweep
