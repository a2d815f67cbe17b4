#include "dst/engine/simulation.hpp"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "dst/engine/end_state.hpp"
#include "dst/engine/memory_estimate.hpp"
#include "phases.hpp"
#include "run_context.hpp"
#include "sampler.hpp"
#include "summarise.hpp"

namespace dst {

const char* ToString(Phase p) {
  switch (p) {
    case Phase::kCompaction: return "compaction";
    case Phase::kSettling: return "settling";
    case Phase::kShear: return "shear";
  }
  return "?";
}

Units DeriveUnits(const RunConfig& c) {
  Units u;
  if (c.control.mode == ControlMode::kPressure) {
    // P = 1, eta0 = 1, d = 1: gammadot = J, k_n = k_n/P, f_cl = f_cl/(P d).
    u.pressure = 1.0;
    u.gammadot = c.control.J;
    u.kn = c.contact.kn;
    u.critical_load = c.friction.fcl;
  } else {
    // f_cl = 1 is the force unit: gammadot = gammadot eta0 d / f_cl, k_n in f_cl/d.
    u.pressure = 0.0;
    u.gammadot = c.control.rate;
    u.kn = c.contact.kn;
    u.critical_load = 1.0;
  }
  u.kt = c.contact.kt_over_kn * u.kn;
  return u;
}

double StableTimeStep(const RunConfig& config, double min_zeta) {
  return config.run.dt_factor * min_zeta / DeriveUnits(config).kn;
}

double IntegratorTimeStep(const RunConfig& config, double min_zeta) {
  if (config.run.integrator != Integrator::kRkc) return StableTimeStep(config, min_zeta);
  const RkcCoefficients c = MakeRkc1(config.run.rkc_stages, config.run.rkc_damping);
  return 0.5 * c.beta * StableTimeStep(config, min_zeta);
}

MotionParams MeasuredShearMotion(const RunConfig& config, const SystemState& s) {
  const Units units = DeriveUnits(config);
  MotionParams mp;
  mp.gammadot = units.gammadot;
  mp.drained = false;  // the paper: drag relative to V^a = gammadot y x, nothing else
  if (config.control.mode == ControlMode::kPressure) {
    mp.wall = WallMotion::kPressureLoad;
    mp.load = units.pressure * s.lx;
    mp.zeta_wall = s.top_wall_drag();
  } else {
    mp.wall = WallMotion::kFixedGap;
  }
  return mp;
}


namespace {

// One run: the phases in order (phases.hpp) on a shared RunContext, then the
// summary and the run file.
class Simulation {
 public:
  Simulation(const RunConfig& config, const Provenance& provenance, const RunOptions& options)
      : ctx_(config, provenance, options) {}

  RunSummary Run();

 private:
  RunSummary Summarise(Termination t, const std::string& message);

  RunContext ctx_;
  const RunConfig& cfg_ = ctx_.cfg;
  const Units& units_ = ctx_.units;
  RunArchive& a_ = ctx_.a;
};

RunSummary Simulation::Summarise(Termination t, const std::string& message) {
  return SummariseArchive(a_, cfg_, units_, t, message, ctx_.clock.WallSeconds(a_.counters),
                          ctx_.clock.CpuSeconds(a_.counters));
}

RunSummary Simulation::Run() {
  std::filesystem::create_directories(ctx_.opt.output_dir);
  const std::string final_path = ctx_.Path("run.h5");
  // A finished run for the same configuration is not run again.
  if (std::filesystem::exists(final_path)) {
    Provenance prov;
    std::string why;
    if (IsRunFile(final_path, &why)) {
      RunSummary done = ReadRunSummary(final_path, &prov);
      if (prov.config_hash == a_.provenance.config_hash &&
          (done.termination == Termination::kCompleted ||
           done.termination == Termination::kTargetErrorReached)) {
        // A run killed between publishing run.h5 and its end state: finish the
        // hand-over here, as the straight run would have (end state, no checkpoint).
        // A run file of an older dst without /checkpoint cannot give one: the
        // finished summary still stands, as it did before end states existed.
        if (!std::filesystem::exists(ctx_.Path(kEndStateFileName)) && HoldsEndState(final_path, nullptr)) {
          EndState end = ReadEndState(final_path);
          end.control_mode = cfg_.control.mode;
          WriteEndState(ctx_.Path(kEndStateFileName), end);
        }
        std::error_code ignored;
        std::filesystem::remove(ctx_.Path("checkpoint.h5"), ignored);
        return done;
      }
    }
  }
  bool resumed = ctx_.TryResume();
  double continued_from_strain = -1.0;
  if (!resumed && ctx_.TryContinue()) {
    resumed = true;
    continued_from_strain = a_.counters.strain;
  }
  if (!resumed) {
    if (cfg_.initial.from.empty()) StartFresh(ctx_); else StartFromEarlierRun(ctx_);
  }
  ctx_.DeriveStateBounds();
  if (!resumed) {
    if (ctx_.need_compaction && !Compact(ctx_))
      return Summarise(Termination::kBlowUp, "during compaction: " + ctx_.blow_up);
    if (ctx_.StopRequested())
      return Summarise(Termination::kInterrupted, "interrupted during compaction; nothing was saved");
    if (!Settle(ctx_)) return Summarise(Termination::kBlowUp, "during settling: " + ctx_.blow_up);
    if (ctx_.StopRequested())
      return Summarise(Termination::kInterrupted, "interrupted during settling; nothing was saved");
    a_.counters.dt = 0.0;
  }
  ctx_.site.shearing = true;
  const ShearEnd end = ctx_.ended_on_target ? ShearEnd{Termination::kTargetErrorReached, *ctx_.ended_on_target}
                                            : Shear(ctx_);
  RunSummary summary = Summarise(end.termination, end.message);
  summary.continued_from_strain = continued_from_strain;
  if (summary.termination == Termination::kCompleted ||
      summary.termination == Termination::kTargetErrorReached) {
    // The final state, with its own contact counts, closes the trajectory.
    if (a_.snapshots.empty() || a_.snapshots.back().step != a_.counters.step) {
      ctx_.RefreshPairForces();
      ctx_.TakeSnapshot();
    }
    // A run that went on from a source stopped on its target holds that source's
    // history, copied from the list the straight run stopped with; its own list, built
    // afresh, may hold the same contacts in another order.
    if (!ctx_.ended_on_target) CopyContactHistory(ctx_.list, &a_.history);
    a_.summary = summary;
    a_.has_summary = true;
    WriteRunArchive(final_path, a_, /*with_checkpoint=*/true);
    // Beside it, the final state alone (~70 KB): a results folder commits it, so a
    // warm start from this run needs no run.h5. Written after run.h5, so an end
    // state never stands for a run that did not finish.
    WriteEndState(ctx_.Path(kEndStateFileName), EndStateOf(a_));
    std::error_code ignored;
    std::filesystem::remove(ctx_.Path("checkpoint.h5"), ignored);
  }
  return summary;
}

}  // namespace

RunSummary RunSimulation(const RunConfig& config, const Provenance& provenance,
                         const RunOptions& options) {
  std::string why;
  if (!config.IsValid(&why)) throw std::invalid_argument("invalid configuration: " + why);
  if (!FitsInMemory(config, PhysicalMemoryBytes(), &why)) throw std::invalid_argument("invalid configuration: " + why);
  Simulation sim(config, provenance, options);
  return sim.Run();
}

}  // namespace dst
