// dst export RUN.h5 --format xyz|lammps-dump [-o FILE]: the snapshots of a run file
// as frames OVITO, VMD and ASE read (extended XYZ, LAMMPS text dump).
//
// Every frame holds all disks, free then bottom wall then top wall, with id, kind,
// position (z = 0), radius, friction coefficient, the per-disk friction flag
// (mu > 0), frictional contacts and angle. Velocities are stored only for the final
// state (/checkpoint), so only the frame of that step carries vx vy vz omega, as the
// last columns (readers that map columns by position from the first frame still
// read the others right). The box is periodic in x over [0, Lx) and bounded in y
// by the walls: from the bottom wall-disk row's lowest edge to the top row's
// highest edge in that frame.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "dst/engine/run_file.hpp"
#include "dst/sweep/files.hpp"

namespace dst::app {

namespace {

enum class ExportFormat { kXyz, kLammpsDump };

struct ExportArgs {
  std::string file;
  std::string format;
  std::string output;  // empty: standard output
};

// One disk of one frame, in the units of the run file (d, the run's time unit).
struct FrameDisk {
  long id;  // 1-based, the same disk in every frame
  ParticleKind kind;
  double x, y, radius, mu, angle;
  int frictional_contacts;
  bool has_velocity;
  double vx, vy, omega;
};

struct Frame {
  long step;
  double time, strain;
  double lx, y_low, y_high;  // the box
  bool has_velocity;
  std::vector<FrameDisk> disks;
};

const char* KindName(ParticleKind k) {
  switch (k) {
    case ParticleKind::kFree: return "disk";
    case ParticleKind::kBottomWall: return "bottom_wall";
    case ParticleKind::kTopWall: return "top_wall";
  }
  return "disk";
}

// LAMMPS atom type: 1 free disk, 2 bottom wall, 3 top wall.
int KindType(ParticleKind k) { return static_cast<int>(k) + 1; }

Frame MakeFrame(const RunArchive& a, const Snapshot& sn) {
  const SystemState& st = a.state;
  const Particles& p = st.p;
  Frame f;
  f.step = sn.step;
  f.time = sn.time;
  f.strain = sn.strain;
  f.lx = st.lx;
  // Velocities exist for the final state only, the frame of the checkpoint's step.
  f.has_velocity = sn.step == a.counters.step && p.vx.size() == sn.x.size();
  double low = 0.0, high = 0.0;
  bool first = true;
  for (std::size_t k = 0; k < sn.x.size(); ++k) {
    FrameDisk d{static_cast<long>(k) + 1, p.kind[k], sn.x[k], sn.y[k], p.radius[k], p.mu[k], sn.theta[k],
                k < sn.frictional_contacts.size() ? sn.frictional_contacts[k] : 0, f.has_velocity,
                f.has_velocity ? p.vx[k] : 0.0, f.has_velocity ? p.vy[k] : 0.0,
                f.has_velocity ? p.omega[k] : 0.0};
    if (first || d.y - d.radius < low) low = d.y - d.radius;
    if (first || d.y + d.radius > high) high = d.y + d.radius;
    first = false;
    f.disks.push_back(d);
  }
  f.y_low = low;
  f.y_high = high;
  return f;
}

// Extended XYZ (OVITO, ASE): atom count, a key=value comment line, one line per disk.
void AppendXyz(const Frame& f, std::string& out) {
  std::string properties =
      "species:S:1:pos:R:3:radius:R:1:id:I:1:friction_coefficient:R:1:frictional:I:1:"
      "frictional_contacts:I:1:angle:R:1";
  if (f.has_velocity) properties += ":velo:R:3:omega:R:1";
  out += fmt::format("{}\n", f.disks.size());
  out += fmt::format(
      "Lattice=\"{} 0 0 0 {} 0 0 0 1\" Origin=\"0 {} -0.5\" pbc=\"T F F\" Properties={} Step={} Time={} Strain={}\n",
      f.lx, f.y_high - f.y_low, f.y_low, properties, f.step, f.time, f.strain);
  for (const FrameDisk& d : f.disks) {
    out += fmt::format("{} {} {} 0 {} {} {} {} {} {}", KindName(d.kind), d.x, d.y, d.radius, d.id, d.mu,
                       d.mu > 0 ? 1 : 0, d.frictional_contacts, d.angle);
    if (d.has_velocity) out += fmt::format(" {} {} 0 {}", d.vx, d.vy, d.omega);
    out += '\n';
  }
}

// LAMMPS text dump (OVITO, VMD): x periodic (pp), y bounded by the walls (ff), z a
// unit slab.
void AppendLammpsDump(const Frame& f, std::string& out) {
  out += fmt::format("ITEM: TIMESTEP\n{}\nITEM: TIME\n{}\n", f.step, f.time);
  out += fmt::format("ITEM: NUMBER OF ATOMS\n{}\n", f.disks.size());
  out += fmt::format("ITEM: BOX BOUNDS pp ff pp\n0 {}\n{} {}\n-0.5 0.5\n", f.lx, f.y_low, f.y_high);
  out += "ITEM: ATOMS id type x y z radius mu frictional frictional_contacts angle";
  if (f.has_velocity) out += " vx vy vz omega";
  out += '\n';
  for (const FrameDisk& d : f.disks) {
    out += fmt::format("{} {} {} {} 0 {} {} {} {} {}", d.id, KindType(d.kind), d.x, d.y, d.radius, d.mu,
                       d.mu > 0 ? 1 : 0, d.frictional_contacts, d.angle);
    if (d.has_velocity) out += fmt::format(" {} {} 0 {}", d.vx, d.vy, d.omega);
    out += '\n';
  }
}

std::string ExportText(const RunArchive& a, ExportFormat format) {
  std::string out;
  for (const Snapshot& sn : a.snapshots) {
    const Frame f = MakeFrame(a, sn);
    if (format == ExportFormat::kXyz) AppendXyz(f, out);
    else AppendLammpsDump(f, out);
  }
  return out;
}

ExportFormat ParseFormat(const std::string& name) {
  return name == "xyz" ? ExportFormat::kXyz : ExportFormat::kLammpsDump;  // CLI11 checked the set
}

int ExportCommand(const ExportArgs& args) {
  RunArchive archive;
  try {
    if (!std::filesystem::exists(args.file)) {
      std::fprintf(stderr, "dst export: %s: no such file\n", args.file.c_str());
      return kExitBadInput;
    }
    std::string why;
    if (!IsRunFile(args.file, &why)) {
      // IsRunFile names the cause; an HDF5 failure alone does not say what was expected.
      if (why.find("not a dst run file") == std::string::npos && why.find("schema version") == std::string::npos)
        why = fmt::format("{}: not a dst run file ({})", args.file, why);
      std::fprintf(stderr, "dst export: %s\n", why.c_str());
      return kExitBadInput;
    }
    archive = ReadRunArchive(args.file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dst export: %s\n", e.what());
    return kExitBadInput;
  }
  if (archive.snapshots.empty()) {
    std::fprintf(stderr, "dst export: %s: has no snapshots (/particles/all/position is empty)\n", args.file.c_str());
    return kExitBadInput;
  }
  const std::string text = ExportText(archive, ParseFormat(args.format));
  if (args.output.empty() || args.output == "-") {
    std::fwrite(text.data(), 1, text.size(), stdout);
    return std::fflush(stdout) == 0 ? kExitOk : kExitFailure;
  }
  try {
    sweep::WriteFileAtomically(args.output, text);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dst export: %s\n", e.what());
    return kExitFailure;
  }
  std::fprintf(stderr, "wrote %s (%zu frames, %zu disks)\n", args.output.c_str(), archive.snapshots.size(),
               archive.snapshots.front().x.size());
  return kExitOk;
}

}  // namespace

void register_export_commands(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  auto* cmd = app.add_subcommand("export", "Write the snapshots of a run file for OVITO/VMD (extended XYZ or LAMMPS dump)");
  cmd->add_option("file", args->file, "run.h5 (or checkpoint.h5)")->required();
  cmd->add_option("--format", args->format, "xyz (extended XYZ) or lammps-dump")
      ->required()
      ->check(CLI::IsMember({"xyz", "lammps-dump"}));
  cmd->add_option("-o,--output", args->output, "output file (default: standard output)");
  cmd->callback([args] { exit_code() = ExportCommand(*args); });
}

}  // namespace dst::app
