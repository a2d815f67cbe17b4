#include "dst/engine/step_benchmark.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include "dst/engine/dynamics.hpp"
#include "dst/engine/neighbor_list.hpp"
#include "dst/engine/packing.hpp"
#include "dst/engine/simulation.hpp"

namespace dst {

RunConfig ReferenceScene(int n) {
  RunConfig c;
  c.system.n = n;
  // keep the cell's aspect ratio of the paper's 948 disks in 47 x ~21
  c.system.lx = 47.0 * std::sqrt(n / 948.0);
  c.system.seed = 1;
  c.control.mode = ControlMode::kPressure;
  c.control.J = 1e-3;
  c.friction.model = FrictionModel::kCriticalLoad;
  c.friction.fcl = 0.1;
  c.contact.kn = 2000.0;
  c.run.dt_factor = RunConfig{}.run.dt_factor;
  c.run.settle_strain = 0.05;
  c.run.settle_time = 0.0;  // the step cost does not need a steady gap
  c.run.sample_every = 0.01;
  c.run.checkpoint_every = 0.0;
  c.output.snapshot_every = 0.0;
  return c;
}

RunArchive PrepareScene(const RunConfig& config, const std::string& work_dir, double strain) {
  RunConfig c = config;
  c.run.strain = strain;
  c.run.transient = 0.0;
  c.run.sample_every = strain / 4;
  Provenance p;
  p.config_hash = "bench-scene";
  RunOptions o;
  o.output_dir = work_dir;
  o.resume = false;
  RunSimulation(c, p, o);
  return ReadRunArchive(work_dir + "/run.h5");
}

StepTiming TimeSteps(const RunConfig& config, const RunArchive& scene, long steps, int threads) {
  SystemState s = scene.state;
  AssignDrag(s);
  const Units u = DeriveUnits(config);
  NeighborList list(0.3);
  list.Build(s);
  list.SetHistory(scene.history.i, scene.history.j, scene.history.xi_x, scene.history.xi_y);
  ForceParams fp;
  fp.kn = u.kn;
  fp.kt = u.kt;
  fp.model = config.friction.model;
  fp.mu = config.friction.mu;
  fp.fcl = u.fcl;
  fp.threads = threads;
  // As a run's steps between samples (a sample every 0.01 strain is one step in
  // ~2500 at J = 1e-3): nothing stored per pair.
  fp.keep_pair_forces = false;
  double min_zeta = std::numeric_limits<double>::infinity();
  for (int k = 0; k < s.n_free; ++k) min_zeta = std::min(min_zeta, s.p.zeta[k]);
  fp.dt = StableTimeStep(config, min_zeta);
  MotionParams mp;
  mp.gammadot = u.gammadot;
  mp.wall = WallMotion::kPressureLoad;
  mp.load = u.pressure * s.lx;
  for (int k = s.first_top(); k < s.total(); ++k) mp.zeta_wall += s.p.zeta[k];
  const long builds_before = list.builds();
  double pairs = 0.0, contacts = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (long step = 0; step < steps; ++step) {
    if (list.NeedsRebuild(s)) list.Build(s);
    const ForceStats st = ComputeContactForces(s, list, fp);
    AdvanceEuler(s, mp, fp.dt);
    if ((step & 63) == 0) {
      pairs += static_cast<double>(list.size());
      contacts += static_cast<double>(st.touching);
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  StepTiming t;
  t.steps = steps;
  t.particles = s.total();
  t.seconds = seconds;
  t.ns_per_particle_step = 1e9 * seconds / (static_cast<double>(steps) * t.particles);
  t.steps_per_strain = 1.0 / (u.gammadot * fp.dt);
  t.seconds_per_strain = seconds / steps * t.steps_per_strain;
  const double samples = std::ceil(steps / 64.0);
  t.pairs_per_particle = pairs / samples / t.particles;
  t.contacts_per_particle = 2.0 * contacts / samples / s.n_free;
  t.list_builds = list.builds() - builds_before;
  return t;
}

}  // namespace dst
