#include "dst/engine/run_file.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "dst/engine/end_state.hpp"
#include "disk_order.hpp"
#include "h5.hpp"
#include "run_file_observables.hpp"
#include "run_file_parts.hpp"
#include "run_file_units.hpp"

namespace dst {

namespace {

using h5::Handle;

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

void WriteRunArchive(const std::string& path, const RunArchive& a, bool with_checkpoint) {
  PublishFile(path, [&](hid_t file) {
    WriteFileHeader(file, kRunSchemaName, kRunSchemaVersion, a.provenance.author);
    const UnitLabeller unit{a.control_mode};
    WriteParticles(file, a, unit);
    WriteObservables(file, a, unit);
    WriteParameters(file, a.provenance);
    if (a.has_summary) WriteSummaryGroup(file, a.summary);
    if (with_checkpoint) WriteCheckpointGroup(file, a, unit);
  });
}

bool IsRunFile(const std::string& path, std::string* why, ContentChecksum* checksum) {
  try {
    if (!IsRegularFile(path)) {
      if (why) *why = path + ": not a regular file";
      return false;
    }
    Handle file = h5::OpenFileReadOnly(path);
    const std::string schema = h5::HasAttr(file, "schema") ? h5::ReadAttrString(file, "schema") : "";
    if (schema == kEndStateSchemaName) {
      // The one file of a run a results folder may keep without its run.h5.
      if (why)
        *why = fmt::format("{}: an end state ({}: a finished run's final state, which warm-starts a new run "
                           "through initial.from), not a run file: this needs the run's full run.h5",
                           path, kEndStateSchemaName);
      return false;
    }
    if (schema != kRunSchemaName) {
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
  if (provenance) ReadParameters(file, provenance);
  return s;
}

bool RunFileHasSummary(const std::string& path) {
  std::string why;
  if (!IsRunFile(path, &why)) throw std::runtime_error(why);
  Handle file = h5::OpenFileReadOnly(path);
  return h5::Exists(file, "summary");
}

RunArchive ReadRunArchive(const std::string& path) {
  std::string why;
  if (!IsRunFile(path, &why)) throw std::runtime_error(why);
  try {
    Handle file = h5::OpenFileReadOnly(path);
    RunArchive a;
    ReadParameters(file, &a.provenance);
    ReadCheckpointGroup(file, a);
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
