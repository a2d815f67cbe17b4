#include "dst/engine/end_state.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "h5.hpp"
#include "run_file_parts.hpp"
#include "run_file_units.hpp"

namespace dst {

EndState EndStateOf(const RunArchive& archive) {
  EndState end;
  end.control_mode = archive.control_mode;
  end.provenance = archive.provenance;
  end.state = archive.state;
  end.history = archive.history;
  end.counters = archive.counters;
  return end;
}

void WriteEndState(const std::string& path, const EndState& end) {
  PublishFile(path, [&](hid_t file) {
    WriteFileHeader(file, kEndStateSchemaName, kEndStateSchemaVersion, end.provenance.author);
    WriteParameters(file, end.provenance);
    // The same fields, names and units as run.h5's /checkpoint, so one reader reads
    // both; compressed, since the file is committed with every run's record.
    WriteCheckpointGroup(file, end, UnitLabeller{end.control_mode}, h5::Storage::kShuffleDeflate);
  }, h5::ChunkIndex::kSmallest);
}

bool HoldsEndState(const std::string& path, std::string* why) {
  auto refuse = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  try {
    if (!IsRegularFile(path)) return refuse(path + ": not a regular file");
    h5::Handle file = h5::OpenFileReadOnly(path);
    const std::string schema = h5::HasAttr(file, "schema") ? h5::ReadAttrString(file, "schema") : "";
    int expected_version = 0;
    if (schema == kRunSchemaName) {
      expected_version = kRunSchemaVersion;
    } else if (schema == kEndStateSchemaName) {
      expected_version = kEndStateSchemaVersion;
    } else {
      return refuse(fmt::format("{}: neither a dst run file ({}) nor an end state ({}): its schema attribute is "
                                "'{}'",
                                path, kRunSchemaName, kEndStateSchemaName, schema));
    }
    const long long version = h5::ReadAttrInt(file, "schema_version");
    if (version != expected_version)
      return refuse(fmt::format("{}: {} schema version {} (this dst reads {})", path, schema, version,
                                expected_version));
    // Every end state was written with a checksum; only run files of older builds lack one.
    if (VerifyContentChecksum(file, path) == ContentChecksum::kAbsent && schema == kEndStateSchemaName)
      return refuse(path + ": corrupt: an end state without its content_checksum");
    if (!h5::IsGroup(file, "checkpoint"))
      return refuse(path + ": has no /checkpoint group (a run file written by an older dst?)");
    return true;
  } catch (const std::exception& e) {
    return refuse(e.what());
  }
}

EndState ReadEndState(const std::string& path) {
  std::string why;
  if (!HoldsEndState(path, &why)) throw std::runtime_error(why);
  try {
    h5::Handle file = h5::OpenFileReadOnly(path);
    EndState end;
    ReadParameters(file, &end.provenance);
    ReadCheckpointGroup(file, end);
    return end;
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("{}: {}", path, e.what()));
  }
}

}  // namespace dst
