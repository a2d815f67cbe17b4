// libFuzzer target: any bytes as a run file. The loader must either accept them
// or raise ConfigError (file:line:col: key: message); anything else is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "dst/sweep/run_file.hpp"
#include "run_tree.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const YAML::Node node = dst::sweep::ParseYamlText(text, "fuzz.yaml");
    (void)dst::sweep::ResolveRunNode(node, "fuzz.yaml");
  } catch (const dst::sweep::ConfigError&) {
  }
  return 0;
}
