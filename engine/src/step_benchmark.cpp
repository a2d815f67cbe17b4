#include "dst/engine/step_benchmark.hpp"

#include <algorithm>
#include <numeric>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <utility>
#include <limits>

#include <fmt/format.h>

#include "checkpoint.hpp"
#include "disk_order.hpp"
#include "dst/engine/dynamics.hpp"
#include "rkc.hpp"
#include "dst/engine/neighbor_list.hpp"
#include "packing.hpp"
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
  // The scene is a state, not a measurement, but a run is complete only with
  // kMinMeasuredSamples behind it in a band that is not empty (small scenes have
  // gaps under 2 x 5 layers). Neither the sampling nor the band changes the
  // trajectory by a bit.
  c.run.sample_every = strain / (2 * kMinMeasuredSamples);
  c.system.excluded_layers = 0.0;
  Provenance p;
  p.config_hash = "bench-scene";
  RunOptions o;
  o.output_dir = work_dir;
  o.resume = false;
  const RunSummary done = RunSimulation(c, p, o);
  if (done.termination != Termination::kCompleted)
    throw std::runtime_error(fmt::format("preparing the benchmark scene: {}: {}", ToString(done.termination),
                                         done.message));
  return ReadRunArchive(work_dir + "/run.h5");
}

RunArchive TileSceneInX(const RunArchive& scene, int copies, RunConfig* config) {
  const SystemState& in = scene.state;
  const int nf = in.n_free, nb = in.n_bottom, nt = in.n_top;
  RunArchive out;
  SystemState& s = out.state;
  s = in;
  s.n_free = copies * nf;
  s.n_bottom = copies * nb;
  s.n_top = copies * nt;
  s.lx = copies * in.lx;
  s.free_area = copies * in.free_area;
  s.max_build_displacement2 = 0.0;
  s.p.resize(static_cast<std::size_t>(s.total()));
  // old index k, copy c -> new index: each group (free, bottom, top) laid out copy by copy
  const auto map = [&](int k, int c) {
    if (k < nf) return c * nf + k;
    if (k < nf + nb) return s.first_bottom() + c * nb + (k - nf);
    return s.first_top() + c * nt + (k - nf - nb);
  };
  for (int c = 0; c < copies; ++c)
    for (int k = 0; k < in.total(); ++k) {
      const auto to = static_cast<std::size_t>(map(k, c));
      const auto from = static_cast<std::size_t>(k);
      s.p.x[to] = in.p.x[from] + c * in.lx;
      for (auto member : {&Particles::y, &Particles::theta, &Particles::vx, &Particles::vy, &Particles::omega,
                          &Particles::radius, &Particles::zeta, &Particles::zeta_rot, &Particles::mu})
        (s.p.*member)[to] = (in.p.*member)[from];
      s.p.kind[to] = in.p.kind[from];
    }
  const ContactHistory& h = scene.history;
  for (int c = 0; c < copies; ++c)
    for (std::size_t q = 0; q < h.i.size(); ++q) {
      const int i = h.i[q], j = h.j[q];
      // A pair across the periodic seam of the original cell joins neighbouring copies.
      const double dx = in.p.x[static_cast<std::size_t>(j)] - in.p.x[static_cast<std::size_t>(i)];
      const int cj = dx > 0.5 * in.lx ? (c + copies - 1) % copies : dx < -0.5 * in.lx ? (c + 1) % copies : c;
      int a = map(i, c), b = map(j, cj);
      double sign = 1.0;
      if (a > b) {  // the list keeps i < j; the spring of (j, i) is minus that of (i, j)
        std::swap(a, b);
        sign = -1.0;
      }
      out.history.i.push_back(a);
      out.history.j.push_back(b);
      out.history.xi_x.push_back(sign * h.xi_x[q]);
      out.history.xi_y.push_back(sign * h.xi_y[q]);
    }
  config->system.n = s.n_free;
  config->system.lx = s.lx;
  return out;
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
  fp.critical_load = u.critical_load;
  fp.threads = threads;
  // As a run's steps between samples (a sample every 0.01 strain is one step in
  // ~2500 at J = 1e-3): nothing stored per pair.
  fp.keep_pair_forces = false;
  double min_zeta = std::numeric_limits<double>::infinity();
  for (int k = 0; k < s.n_free; ++k) min_zeta = std::min(min_zeta, s.p.zeta[k]);
  const bool rkc = config.run.integrator == Integrator::kRkc;
  const double dt = IntegratorTimeStep(config, min_zeta);
  fp.dt = rkc ? 0.0 : dt;  // rkc: the springs are state, the kernel only projects them
  fp.store_normals = rkc;
  std::optional<RkcStepper> stepper;
  if (rkc) stepper.emplace(MakeRkc1(config.run.rkc_stages, config.run.rkc_damping));
  const MotionParams mp = MeasuredShearMotion(config, s);
  const long builds_before = list.builds();
  double pairs = 0.0, contacts = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (long step = 0; step < steps; ++step) {
    if (list.NeedsRebuild(s)) list.Build(s);
    const ForceStats st = ComputeContactForces(s, list, fp);
    if (stepper) {
      ComputeVelocities(s, mp);
      stepper->BeginStep(s, list);
      std::string why;
      if (!stepper->FinishStep(s, list, fp, mp, dt, 0.25 * list.skin(), &why))
        throw std::runtime_error("bench: " + why);
    } else {
      AdvanceEuler(s, mp, dt);
    }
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
  t.steps_per_strain = 1.0 / (u.gammadot * dt);
  t.evaluations_per_strain = t.steps_per_strain * (rkc ? config.run.rkc_stages : 1);
  t.seconds_per_strain = seconds / steps * t.steps_per_strain;
  const double samples = std::ceil(steps / 64.0);
  t.pairs_per_particle = pairs / samples / t.particles;
  t.ns_per_pair_step = 1e9 * seconds / (static_cast<double>(steps) * pairs / samples);
  t.contacts_per_particle = 2.0 * contacts / samples / s.n_free;
  t.list_builds = list.builds() - builds_before;
  return t;
}

std::vector<std::vector<StepTiming>> TimeInRounds(const std::vector<TimedCase>& cases, int rounds) {
  std::vector<std::vector<StepTiming>> timings(cases.size());
  for (int round = 0; round < rounds; ++round)
    for (std::size_t c = 0; c < cases.size(); ++c)
      timings[c].push_back(TimeSteps(*cases[c].config, *cases[c].scene, cases[c].steps, cases[c].threads));
  return timings;
}

const char* ToString(BenchDiskOrder order) {
  switch (order) {
    case BenchDiskOrder::kAsPrepared: return "as_prepared";
    case BenchDiskOrder::kShuffled: return "shuffled";
    case BenchDiskOrder::kSorted: return "sorted";
  }
  return "?";
}

RunArchive WithDiskOrder(const RunArchive& scene, BenchDiskOrder order, std::uint64_t seed) {
  if (order == BenchDiskOrder::kAsPrepared) return scene;
  RunArchive out = scene;
  SystemState& s = out.state;
  AssignDrag(s);
  NeighborList list(kRunNeighborSkin);
  list.Build(s);
  list.SetHistory(scene.history.i, scene.history.j, scene.history.xi_x, scene.history.xi_y);
  std::vector<int> shuffled(static_cast<std::size_t>(s.n_free));
  std::iota(shuffled.begin(), shuffled.end(), 0);
  std::mt19937_64 rng(seed);
  for (std::size_t k = shuffled.size(); k > 1; --k)
    std::swap(shuffled[k - 1], shuffled[static_cast<std::size_t>(Uniform01(rng) * static_cast<double>(k))]);
  ReorderFreeDisks(s, list, shuffled);
  if (order == BenchDiskOrder::kSorted) ResortFreeDisks(s, list);
  // All the list's pairs, zero springs too, as a run's checkpoint keeps them.
  CopyContactHistory(list, &out.history);
  return out;
}

double MedianContactIndexDistance(const RunArchive& scene) {
  // Touching pairs by geometry, not by spring: a scene's history may hold every
  // list pair (a checkpoint) or only the springs, and frictionless ones have none.
  const SystemState& s = scene.state;
  const Particles& p = s.p;
  std::vector<int> d;
  for (std::size_t k = 0; k < scene.history.i.size(); ++k) {
    const int i = scene.history.i[k], j = scene.history.j[k];
    if (i >= s.n_free || j >= s.n_free) continue;
    double dx = p.x[static_cast<std::size_t>(j)] - p.x[static_cast<std::size_t>(i)];
    dx -= s.lx * std::round(dx / s.lx);
    const double dy = p.y[static_cast<std::size_t>(j)] - p.y[static_cast<std::size_t>(i)];
    const double reach = p.radius[static_cast<std::size_t>(i)] + p.radius[static_cast<std::size_t>(j)];
    if (dx * dx + dy * dy < reach * reach) d.push_back(std::abs(j - i));
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

}  // namespace dst
