#include "dst/engine/run_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <type_traits>
#include <stdexcept>

#include <fmt/format.h>

#include "dst/version.hpp"
#include "disk_order.hpp"
#include "h5.hpp"
#include "run_file_observables.hpp"
#include "run_file_units.hpp"

namespace dst {

namespace {

using h5::Handle;

constexpr const char* kContentChecksumAttribute = "content_checksum";
// /h5md/author name of a file whose writer was not told who ran it.
constexpr const char* kUnknownAuthor = "unknown";

// A directory, a FIFO or a device (through a link) is no run file, and HDF5 must
// never be handed one: a FIFO blocks its open, a device reads without end.
bool IsRegularFile(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

template <class T>
std::vector<long long> ToLL(const std::vector<T>& v) {
  return std::vector<long long>(v.begin(), v.end());
}

void WriteSummaryGroup(hid_t file, const RunSummary& s) {
  Handle g = h5::CreateGroup(file, "summary");
  for (const auto& f : kSummaryEstimates) {
    h5::AttrDouble(g, f.name, (s.*f.member).value);
    h5::AttrDouble(g, std::string(f.name) + "_err", (s.*f.member).err);
    h5::AttrInt(g, std::string(f.name) + "_err_converged", (s.*f.member).converged ? 1 : 0);
  }
  for (const auto& f : kSummaryScalars) h5::AttrDouble(g, f.name, s.*f.member);
  h5::AttrInt(g, "steps", s.steps);
  h5::AttrInt(g, "samples", s.samples);
  h5::AttrInt(g, "transient_detected", s.transient_detected ? 1 : 0);
  h5::AttrString(g, "termination", ToString(s.termination));
  h5::AttrString(g, "message", s.message);
}

Termination TerminationFromString(const std::string& t) {
  for (Termination v : {Termination::kCompleted, Termination::kTargetErrorReached,
                        Termination::kInterrupted, Termination::kBlowUp, Termination::kNoMeasurement})
    if (t == ToString(v)) return v;
  throw std::runtime_error("unknown termination '" + t + "'");
}

RunSummary ReadSummaryGroup(hid_t file) {
  Handle g = h5::OpenGroup(file, "summary");
  RunSummary s;
  constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
  for (const auto& f : kSummaryEstimates) {
    // An estimate added after the file was written (chi_f_force) reads as NaN.
    const bool present = h5::HasAttr(g, f.name);
    (s.*f.member).value = present ? h5::ReadAttrDouble(g, f.name) : kUnknown;
    (s.*f.member).err = present ? h5::ReadAttrDouble(g, std::string(f.name) + "_err") : kUnknown;
    // Files older than the flag: not known to be converged.
    const std::string flag = std::string(f.name) + "_err_converged";
    (s.*f.member).converged = h5::HasAttr(g, flag) && h5::ReadAttrInt(g, flag) != 0;
  }
  // A field added after the file was written reads as NaN (unknown), not as an error.
  for (const auto& f : kSummaryScalars)
    s.*f.member = h5::HasAttr(g, f.name) ? h5::ReadAttrDouble(g, f.name) : std::numeric_limits<double>::quiet_NaN();
  s.steps = h5::ReadAttrInt(g, "steps");
  s.samples = h5::ReadAttrInt(g, "samples");
  s.transient_detected = h5::ReadAttrInt(g, "transient_detected") != 0;
  s.termination = TerminationFromString(h5::ReadAttrString(g, "termination"));
  s.message = h5::ReadAttrString(g, "message");
  return s;
}

// H5MD time-dependent box: edges {step, time, value [F][2]} with step and time
// hard links to the group's position (H5MD requires them equal), one row [Lx, h]
// per snapshot: the gap moves under pressure control.
void WriteBox(hid_t group, const RunArchive& a, const UnitLabeller& unit) {
  Handle box = h5::CreateGroup(group, "box");
  h5::AttrInt(box, "dimension", 2);
  h5::AttrStrings(box, "boundary", {"periodic", "none"});
  Handle edges = h5::CreateGroup(box, "edges");
  h5::HardLink(group, "position/step", edges, "step");
  h5::HardLink(group, "position/time", edges, "time");
  std::vector<double> value;
  for (const Snapshot& sn : a.snapshots) {
    value.push_back(a.state.lx);
    value.push_back(sn.gap);
  }
  h5::WriteDoubles(edges, "value", value, {static_cast<hsize_t>(a.snapshots.size()), 2});
  unit(edges, "value", Dimension::kLength);
}

void WriteParticles(hid_t file, const RunArchive& a, const UnitLabeller& unit) {
  const SystemState& st = a.state;
  Handle particles = h5::CreateGroup(file, "particles");
  const std::size_t nsnap = a.snapshots.size();
  std::vector<long long> step;
  std::vector<double> time, strain;
  for (const auto& sn : a.snapshots) {
    step.push_back(sn.step);
    time.push_back(sn.time);
    strain.push_back(sn.strain);
  }
  // Snapshots hold the disks by creation label (RunContext::TakeSnapshot), and so
  // do the per-disk constants here.
  const std::vector<int> slot = SlotOfLabel(st.p);
  auto write_group = [&](const char* name, int first, int count) {
    Handle g = h5::CreateGroup(particles, name);
    std::vector<double> diameter(count);
    for (int k = 0; k < count; ++k) diameter[k] = 2.0 * st.p.radius[slot[first + k]];
    h5::WriteDoubles(g, "diameter", diameter);
    unit(g, "diameter", Dimension::kLength);
    std::vector<double> pos, angle, fric;
    pos.reserve(nsnap * count * 2);
    for (const auto& sn : a.snapshots) {
      for (int k = 0; k < count; ++k) {
        pos.push_back(sn.x[first + k]);
        pos.push_back(sn.y[first + k]);
        angle.push_back(sn.theta[first + k]);
        fric.push_back(sn.frictional_contacts.empty() ? 0.0 : sn.frictional_contacts[first + k]);
      }
    }
    const hsize_t ns = nsnap, nc = static_cast<hsize_t>(count);
    WriteElement(g, "position", step, time, pos, {ns, nc, 2}, Dimension::kLength, unit);
    {
      Handle position = h5::OpenGroup(g, "position");
      h5::WriteDoubles(position, "strain", strain);
      unit(position, "strain", Dimension::kNumber);
    }
    WriteBox(g, a, unit);
    WriteElement(g, "angle", step, time, angle, {ns, nc}, Dimension::kAngle, unit);
    WriteElement(g, "frictional_contacts", step, time, fric, {ns, nc}, Dimension::kNumber, unit);
    return g;
  };
  {
    Handle all = write_group("all", 0, st.n_free);
    std::vector<double> mu(st.n_free);
    for (int k = 0; k < st.n_free; ++k) mu[k] = st.p.mu[slot[k]];
    h5::WriteDoubles(all, "friction_coefficient", mu);
    unit(all, "friction_coefficient", Dimension::kNumber);
  }
  {
    Handle walls = write_group("walls", st.n_free, st.n_bottom + st.n_top);
    std::vector<long long> which;
    for (int k = st.n_free; k < st.total(); ++k)
      which.push_back(st.p.kind[k] == ParticleKind::kTopWall ? 1 : 0);
    h5::WriteInts(walls, "top", which);
    unit(walls, "top", Dimension::kNumber);
  }
}

void WriteParameters(hid_t file, const Provenance& p) {
  Handle g = h5::CreateGroup(file, "parameters");
  h5::WriteString(g, "resolved_yaml", p.resolved_yaml);
  h5::AttrString(g, "config_hash", p.config_hash);
  h5::AttrString(g, "git_describe", p.git_describe.empty() ? kGitDescribe : p.git_describe);
  h5::AttrString(g, "command_line", p.command_line);
  h5::AttrInt(g, "seed", static_cast<long long>(p.seed));
}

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

// The one list of /checkpoint fields, in file order: WriteCheckpoint and
// ReadCheckpoint both walk it, so the two can never disagree. The counts come
// first: the per-particle arrays are sized by them.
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
  template <class T>
  void operator()(const CheckpointField& f, const T& value) const {
    if constexpr (std::is_same_v<T, std::vector<double>>) {
      h5::WriteDoubles(group, f.name, value);
      unit(group, f.name, f.dimension);
    } else if constexpr (std::is_same_v<T, std::vector<int>> || std::is_same_v<T, std::vector<ParticleKind>>) {
      if (f.storage == CheckpointStorage::kOptionalPerParticle && value.empty()) return;
      std::vector<long long> wide;
      wide.reserve(value.size());
      for (auto v : value) wide.push_back(static_cast<long long>(v));
      h5::WriteInts(group, f.name, wide);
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

void WriteCheckpoint(hid_t file, const RunArchive& a, const UnitLabeller& unit) {
  Handle g = h5::CreateGroup(file, "checkpoint");
  ForEachCheckpointField(a, CheckpointWriter{g, unit});
}

void ReadCheckpoint(hid_t file, RunArchive& a) {
  if (!h5::Exists(file, "checkpoint")) throw std::runtime_error("has no /checkpoint group (written by an older dst?)");
  Handle g = h5::OpenGroup(file, "checkpoint");
  ForEachCheckpointField(a, CheckpointReader{g, &a.state});
}

// The gap of each snapshot: the box time series of files since it was one; in
// older files (box/edges a dataset: the final box only) the wall rows' mean
// heights, since every disk of a wall moves with it.
void ReadSnapshotGaps(hid_t all, const SystemState& st, std::vector<Snapshot>* snapshots) {
  if (h5::IsGroup(all, "box/edges")) {
    Handle edges = h5::OpenGroup(all, "box/edges");
    const std::vector<double> value = h5::ReadDoubles(edges, "value");
    if (value.size() != 2 * snapshots->size())
      throw std::runtime_error(fmt::format("/particles/all/box/edges/value has {} numbers for {} snapshots",
                                           value.size(), snapshots->size()));
    for (std::size_t k = 0; k < snapshots->size(); ++k) (*snapshots)[k].gap = value[2 * k + 1];
    return;
  }
  const int nb = st.n_bottom, nt = st.n_top;
  for (Snapshot& sn : *snapshots) {
    double bottom = 0.0, top = 0.0;
    for (int k = 0; k < nb; ++k) bottom += sn.y[st.n_free + k];
    for (int k = 0; k < nt; ++k) top += sn.y[st.n_free + nb + k];
    sn.gap = (nt > 0 ? top / nt : st.y_top) - (nb > 0 ? bottom / nb : st.y_bottom);
  }
}

}  // namespace

namespace {

// Files of builds before the checksum have none: accepted, since runs in progress
// resume from such checkpoints (ReadCheckpointToResume warns). A checksum that is
// present and wrong is always corruption.
ContentChecksum VerifyContentChecksum(hid_t file, const std::string& path) {
  if (!h5::HasAttr(file, kContentChecksumAttribute)) return ContentChecksum::kAbsent;
  const std::string stored = h5::ReadAttrString(file, kContentChecksumAttribute);
  std::string actual;
  try {
    actual = h5::ContentDigest(file, kContentChecksumAttribute);
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("{}: corrupt: {}", path, e.what()));
  }
  if (stored != actual)
    throw std::runtime_error(fmt::format("{}: corrupt: its contents give checksum {}, the file says {}", path,
                                         actual, stored));
  return ContentChecksum::kVerified;
}

// Writes bytes to path with every error checked (EFBIG, ENOSPC, EACCES...), then
// fsyncs, so a rename afterwards publishes only complete files.
void WriteBytes(const std::string& path, const std::vector<unsigned char>& bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot create {}: {}", path, std::strerror(errno)));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      throw std::runtime_error(fmt::format("cannot write {}: {} (disk full or read-only?)", path,
                                           std::strerror(err)));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0)
    throw std::runtime_error(fmt::format("cannot write {}: {}", path, std::strerror(errno)));
}

}  // namespace

void WriteRunArchive(const std::string& path, const RunArchive& a, bool with_checkpoint) {
  const std::string part = path + ".part";
  try {
    std::vector<unsigned char> image;
    {
      Handle file = h5::CreateInMemoryFile(part);
      h5::AttrString(file, "schema", kRunSchemaName);
      h5::AttrInt(file, "schema_version", kRunSchemaVersion);
      {
        Handle h5md = h5::CreateGroup(file, "h5md");
        h5::AttrInts(h5md, "version", {1, 1});
        Handle author = h5::CreateGroup(h5md, "author");
        h5::AttrString(author, "name", a.provenance.author.empty() ? kUnknownAuthor : a.provenance.author);
        Handle creator = h5::CreateGroup(h5md, "creator");
        h5::AttrString(creator, "name", "dst");
        h5::AttrString(creator, "version", kGitDescribe);
      }
      const UnitLabeller unit{a.control_mode};
      WriteParticles(file, a, unit);
      WriteObservables(file, a, unit);
      WriteParameters(file, a.provenance);
      if (a.has_summary) WriteSummaryGroup(file, a.summary);
      if (with_checkpoint) WriteCheckpoint(file, a, unit);
      // Last, over everything above: a reader recomputes it (VerifyContentChecksum).
      h5::AttrString(file, kContentChecksumAttribute, h5::ContentDigest(file, kContentChecksumAttribute));
      image = h5::FileImage(file);
    }
    WriteBytes(part, image);
    std::filesystem::rename(part, path);
  } catch (const std::exception& e) {
    std::error_code ignored;
    std::filesystem::remove(part, ignored);
    throw std::runtime_error(fmt::format("writing {}: {}", path, e.what()));
  }
}

bool IsRunFile(const std::string& path, std::string* why, ContentChecksum* checksum) {
  try {
    if (!IsRegularFile(path)) {
      if (why) *why = path + ": not a regular file";
      return false;
    }
    Handle file = h5::OpenFileReadOnly(path);
    if (!h5::HasAttr(file, "schema") || h5::ReadAttrString(file, "schema") != kRunSchemaName) {
      if (why) *why = path + ": not a dst run file (schema attribute is not 'dst.run')";
      return false;
    }
    const long long v = h5::ReadAttrInt(file, "schema_version");
    if (v != kRunSchemaVersion) {
      if (why) *why = fmt::format("{}: schema version {} (this dst reads {})", path, v, kRunSchemaVersion);
      return false;
    }
    const ContentChecksum verified = VerifyContentChecksum(file, path);
    if (checksum) *checksum = verified;
    return true;
  } catch (const std::exception& e) {
    if (why) *why = e.what();
    return false;
  }
}

std::string RunFileCorruption(const std::string& path) {
  if (!IsRegularFile(path)) return path + ": not a regular file";
  try {
    Handle file = h5::OpenFileReadOnly(path);
    VerifyContentChecksum(file, path);
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}

RunSummary ReadRunSummary(const std::string& path, Provenance* provenance) {
  std::string why;
  if (!IsRunFile(path, &why)) throw std::runtime_error(why);
  Handle file = h5::OpenFileReadOnly(path);
  if (!h5::Exists(file, "summary"))
    throw std::runtime_error(path + ": has no /summary (an unfinished checkpoint?)");
  RunSummary s = ReadSummaryGroup(file);
  if (provenance) {
    Handle g = h5::OpenGroup(file, "parameters");
    provenance->resolved_yaml = h5::ReadString(g, "resolved_yaml");
    provenance->config_hash = h5::ReadAttrString(g, "config_hash");
    provenance->git_describe = h5::ReadAttrString(g, "git_describe");
    provenance->command_line = h5::ReadAttrString(g, "command_line");
    provenance->seed = static_cast<std::uint64_t>(h5::ReadAttrInt(g, "seed"));
  }
  return s;
}

RunArchive ReadRunArchive(const std::string& path) {
  std::string why;
  if (!IsRunFile(path, &why)) throw std::runtime_error(why);
  try {
    Handle file = h5::OpenFileReadOnly(path);
    RunArchive a;
    {
      Handle g = h5::OpenGroup(file, "parameters");
      a.provenance.resolved_yaml = h5::ReadString(g, "resolved_yaml");
      a.provenance.config_hash = h5::ReadAttrString(g, "config_hash");
      a.provenance.git_describe = h5::ReadAttrString(g, "git_describe");
      a.provenance.command_line = h5::ReadAttrString(g, "command_line");
      a.provenance.seed = static_cast<std::uint64_t>(h5::ReadAttrInt(g, "seed"));
    }
    ReadCheckpoint(file, a);
    const SystemState& st = a.state;

    ReadObservables(file, &a);
    // Snapshots
    Handle particles = h5::OpenGroup(file, "particles");
    Handle all = h5::OpenGroup(particles, "all");
    Handle walls = h5::OpenGroup(particles, "walls");
    Handle all_pos = h5::OpenGroup(all, "position");
    Handle wall_pos = h5::OpenGroup(walls, "position");
    const auto step = h5::ReadInts(all_pos, "step");
    const auto time = h5::ReadDoubles(all_pos, "time");
    const auto fpos = h5::ReadDoubles(all_pos, "value");
    const auto wpos = h5::ReadDoubles(wall_pos, "value");
    Handle all_ang = h5::OpenGroup(all, "angle");
    Handle wall_ang = h5::OpenGroup(walls, "angle");
    const auto fang = h5::ReadDoubles(all_ang, "value");
    const auto wang = h5::ReadDoubles(wall_ang, "value");
    Handle all_fc = h5::OpenGroup(all, "frictional_contacts");
    Handle wall_fc = h5::OpenGroup(walls, "frictional_contacts");
    const auto ffc = h5::ReadDoubles(all_fc, "value");
    const auto wfc = h5::ReadDoubles(wall_fc, "value");
    const int nf = st.n_free, nw = st.n_bottom + st.n_top;
    for (std::size_t sidx = 0; sidx < step.size(); ++sidx) {
      Snapshot sn;
      sn.step = step[sidx];
      sn.time = time[sidx];
      for (int k = 0; k < nf; ++k) {
        sn.x.push_back(fpos[(sidx * nf + k) * 2]);
        sn.y.push_back(fpos[(sidx * nf + k) * 2 + 1]);
        sn.theta.push_back(fang[sidx * nf + k]);
        sn.frictional_contacts.push_back(static_cast<int>(ffc[sidx * nf + k]));
      }
      for (int k = 0; k < nw; ++k) {
        sn.x.push_back(wpos[(sidx * nw + k) * 2]);
        sn.y.push_back(wpos[(sidx * nw + k) * 2 + 1]);
        sn.theta.push_back(wang[sidx * nw + k]);
        sn.frictional_contacts.push_back(static_cast<int>(wfc[sidx * nw + k]));
      }
      a.snapshots.push_back(std::move(sn));
    }
    {
      const auto ss = h5::ReadDoubles(all_pos, "strain");
      for (std::size_t k = 0; k < ss.size() && k < a.snapshots.size(); ++k) a.snapshots[k].strain = ss[k];
    }
    ReadSnapshotGaps(all, st, &a.snapshots);
    if (h5::Exists(file, "h5md/author")) {
      Handle author = h5::OpenGroup(file, "h5md/author");
      if (h5::HasAttr(author, "name")) a.provenance.author = h5::ReadAttrString(author, "name");
    }
    if (h5::Exists(file, "summary")) {
      a.summary = ReadSummaryGroup(file);
      a.has_summary = true;
    }
    return a;
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("{}: {}", path, e.what()));
  }
}

}  // namespace dst
