// What run.h5 (run_file.cpp) and end_state.h5 (end_state.cpp) share: the root
// schema and H5MD header, /parameters, the /checkpoint group (one field list that
// both writers and all readers walk), the content checksum and the atomic
// publication of a file. Internal to the engine.
#pragma once

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <fmt/format.h>
#include <hdf5.h>

#include "dst/engine/run_file.hpp"
#include "h5.hpp"
#include "run_file_units.hpp"

namespace dst {

inline constexpr const char* kContentChecksumAttribute = "content_checksum";

// A directory, a FIFO or a device (through a link) is no run file, and HDF5 must
// never be handed one: a FIFO blocks its open, a device reads without end.
bool IsRegularFile(const std::string& path);

// Files of builds before the checksum have none (kAbsent). A checksum that is
// present and wrong throws "PATH: corrupt: ...".
ContentChecksum VerifyContentChecksum(hid_t file, const std::string& path);

// The root `schema` and `schema_version` attributes and the /h5md group (version,
// author, creator = this dst).
void WriteFileHeader(hid_t file, const char* schema, int schema_version, const std::string& author);

void WriteParameters(hid_t file, const Provenance& p);
// /parameters and the /h5md/author name (where the file has one) into *p.
void ReadParameters(hid_t file, Provenance* p);

// Builds the file in memory (build(file)), adds the content checksum over it, and
// writes it to path + ".part", fsynced, then renamed to path: a reader never sees
// half a file. Throws "writing PATH: ..." (the .part file removed).
void PublishFile(const std::string& path, const std::function<void(hid_t file)>& build,
                 h5::ChunkIndex chunk_index = h5::ChunkIndex::kDefault);

// Where a /checkpoint field lives: an attribute of the group, a dataset with one
// entry per particle (checked against the counts), the same but written only when
// not empty (and read as empty when absent), or a dataset of any length.
enum class CheckpointStorage { kAttribute, kPerParticle, kOptionalPerParticle, kDataset };

struct CheckpointField {
  const char* name;
  CheckpointStorage storage;
  // An attribute added after older checkpoints were written reads as this when
  // absent; without one a missing field is an error.
  std::optional<double> if_absent = std::nullopt;
  Dimension dimension = Dimension::kNumber;  // the `unit` of a dataset field
};

// The one list of /checkpoint fields, in file order: the writer and the reader
// both walk it, for run.h5, checkpoint.h5 and end_state.h5 alike (Archive is a
// RunArchive or an EndState), so none of them can disagree. The counts come first:
// the per-particle arrays are sized by them.
template <class Archive, class Visitor>
void ForEachCheckpointField(Archive& a, Visitor&& visit) {
  using S = CheckpointStorage;
  auto& st = a.state;
  auto& p = st.p;
  visit(CheckpointField{"n_free", S::kAttribute}, st.n_free);
  visit(CheckpointField{"n_bottom", S::kAttribute}, st.n_bottom);
  visit(CheckpointField{"n_top", S::kAttribute}, st.n_top);
  visit(CheckpointField{"x", S::kPerParticle, std::nullopt, Dimension::kLength}, p.x);
  visit(CheckpointField{"y", S::kPerParticle, std::nullopt, Dimension::kLength}, p.y);
  visit(CheckpointField{"theta", S::kPerParticle, std::nullopt, Dimension::kAngle}, p.theta);
  visit(CheckpointField{"vx", S::kPerParticle, std::nullopt, Dimension::kVelocity}, p.vx);
  visit(CheckpointField{"vy", S::kPerParticle, std::nullopt, Dimension::kVelocity}, p.vy);
  visit(CheckpointField{"omega", S::kPerParticle, std::nullopt, Dimension::kRate}, p.omega);
  visit(CheckpointField{"radius", S::kPerParticle, std::nullopt, Dimension::kLength}, p.radius);
  visit(CheckpointField{"mu", S::kPerParticle, std::nullopt, Dimension::kNumber}, p.mu);
  visit(CheckpointField{"kind", S::kPerParticle, std::nullopt, Dimension::kNumber}, p.kind);
  // The creation labels, once a run has re-sorted its disks (disk_order.hpp).
  visit(CheckpointField{"id", S::kOptionalPerParticle, std::nullopt, Dimension::kNumber}, p.id);
  visit(CheckpointField{"lx", S::kAttribute}, st.lx);
  visit(CheckpointField{"y_bottom", S::kAttribute}, st.y_bottom);
  visit(CheckpointField{"y_top", S::kAttribute}, st.y_top);
  visit(CheckpointField{"v_top", S::kAttribute}, st.v_top);
  visit(CheckpointField{"wall_radius_bottom", S::kAttribute}, st.wall_radius_bottom);
  visit(CheckpointField{"wall_radius_top", S::kAttribute}, st.wall_radius_top);
  visit(CheckpointField{"free_area", S::kAttribute}, st.free_area);
  auto& h = a.history;
  visit(CheckpointField{"history_i", S::kDataset, std::nullopt, Dimension::kNumber}, h.i);
  visit(CheckpointField{"history_j", S::kDataset, std::nullopt, Dimension::kNumber}, h.j);
  visit(CheckpointField{"history_xi_x", S::kDataset, std::nullopt, Dimension::kLength}, h.xi_x);
  visit(CheckpointField{"history_xi_y", S::kDataset, std::nullopt, Dimension::kLength}, h.xi_y);
  auto& c = a.counters;
  visit(CheckpointField{"step", S::kAttribute}, c.step);
  visit(CheckpointField{"compaction_steps", S::kAttribute}, c.compaction_steps);
  visit(CheckpointField{"time", S::kAttribute}, c.time);
  visit(CheckpointField{"strain", S::kAttribute}, c.strain);
  visit(CheckpointField{"next_sample", S::kAttribute}, c.next_sample);
  visit(CheckpointField{"next_snapshot", S::kAttribute}, c.next_snapshot);
  visit(CheckpointField{"next_checkpoint", S::kAttribute}, c.next_checkpoint);
  visit(CheckpointField{"next_target_check", S::kAttribute, -1.0}, c.next_target_check);  // < 0: unset
  visit(CheckpointField{"next_disk_sort", S::kAttribute, -1.0}, c.next_disk_sort);        // < 0: unset
  visit(CheckpointField{"dt", S::kAttribute}, c.dt);
  visit(CheckpointField{"wall_seconds", S::kAttribute}, c.wall_seconds);
  visit(CheckpointField{"cpu_seconds", S::kAttribute, 0.0}, c.cpu_seconds);
  visit(CheckpointField{"list_builds", S::kAttribute}, c.list_builds);
}

struct CheckpointWriter {
  hid_t group;
  UnitLabeller unit;
  h5::Storage storage = h5::Storage::kCompressLarge;
  template <class T>
  void operator()(const CheckpointField& f, const T& value) const {
    if constexpr (std::is_same_v<T, std::vector<double>>) {
      h5::WriteDoubles(group, f.name, value, {}, storage);
      unit(group, f.name, f.dimension);
    } else if constexpr (std::is_same_v<T, std::vector<int>> || std::is_same_v<T, std::vector<ParticleKind>>) {
      if (f.storage == CheckpointStorage::kOptionalPerParticle && value.empty()) return;
      std::vector<long long> wide;
      wide.reserve(value.size());
      for (auto v : value) wide.push_back(static_cast<long long>(v));
      h5::WriteInts(group, f.name, wide, {}, storage);
      unit(group, f.name, f.dimension);
    } else if constexpr (std::is_integral_v<T>) {
      h5::AttrInt(group, f.name, value);
    } else {
      static_assert(std::is_same_v<T, double>);
      h5::AttrDouble(group, f.name, value);
    }
  }
};

struct CheckpointReader {
  hid_t group;
  SystemState* state;  // the per-particle arrays are sized by its counts
  template <class T>
  void operator()(const CheckpointField& f, T& value) const {
    if constexpr (std::is_same_v<T, std::vector<double>> || std::is_same_v<T, std::vector<int>> ||
                  std::is_same_v<T, std::vector<ParticleKind>>) {
      if (f.storage == CheckpointStorage::kOptionalPerParticle && !h5::Exists(group, f.name)) {
        value.clear();
        return;
      }
      T read;
      if constexpr (std::is_same_v<T, std::vector<double>>) {
        read = h5::ReadDoubles(group, f.name);
      } else {
        for (auto v : h5::ReadInts(group, f.name)) read.push_back(static_cast<typename T::value_type>(v));
      }
      if (f.storage == CheckpointStorage::kPerParticle || f.storage == CheckpointStorage::kOptionalPerParticle) {
        const auto expected = static_cast<std::size_t>(state->total());
        if (read.size() != expected)
          throw std::runtime_error(
              fmt::format("/checkpoint/{} has {} entries, expected {}", f.name, read.size(), expected));
        // The first per-particle field sizes every array (forces, drags too).
        if (state->p.size() != expected) state->p.resize(expected);
      }
      value = std::move(read);
    } else {
      if (f.if_absent && !h5::HasAttr(group, f.name)) {
        value = static_cast<T>(*f.if_absent);
      } else if constexpr (std::is_integral_v<T>) {
        value = static_cast<T>(h5::ReadAttrInt(group, f.name));
      } else {
        value = h5::ReadAttrDouble(group, f.name);
      }
    }
  }
};

template <class Archive>
void WriteCheckpointGroup(hid_t file, const Archive& a, const UnitLabeller& unit,
                          h5::Storage storage = h5::Storage::kCompressLarge) {
  h5::Handle g = h5::CreateGroup(file, "checkpoint");
  ForEachCheckpointField(a, CheckpointWriter{g, unit, storage});
}

template <class Archive>
void ReadCheckpointGroup(hid_t file, Archive& a) {
  if (!h5::Exists(file, "checkpoint")) throw std::runtime_error("has no /checkpoint group (written by an older dst?)");
  h5::Handle g = h5::OpenGroup(file, "checkpoint");
  ForEachCheckpointField(a, CheckpointReader{g, &a.state});
}

}  // namespace dst
