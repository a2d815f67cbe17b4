// ContinuationProblem (simulation.hpp): when a run may go on from a finished run
// of another configuration and still give the bits of a straight run.
#include <cmath>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "dst/engine/simulation.hpp"
#include "phases.hpp"
#include "sampler.hpp"

namespace dst {

namespace {

// The run.* keys other than the stopping pair, each named for the message.
std::string RunSettingsDifference(RunSettings a, const RunSettings& b) {
  a.strain = b.strain;
  a.max_time = b.max_time;
  if (a == b) return "";
  const std::pair<const char*, double RunSettings::*> reals[] = {
      {"run.transient", &RunSettings::transient},
      {"run.settle_strain", &RunSettings::settle_strain},
      {"run.settle_time", &RunSettings::settle_time},
      {"run.undrained_settle_time", &RunSettings::undrained_settle_time},
      {"run.dt_factor", &RunSettings::dt_factor},
      {"run.rkc_damping", &RunSettings::rkc_damping},
      {"run.max_displacement", &RunSettings::max_displacement},
      {"run.sample_every", &RunSettings::sample_every},
      {"run.checkpoint_every", &RunSettings::checkpoint_every},
      {"run.target_rel_error", &RunSettings::target_rel_error},
      {"run.target_phi_error", &RunSettings::target_phi_error},
      {"run.min_measure_time", &RunSettings::min_measure_time},
      {"run.max_overlap", &RunSettings::max_overlap},
  };
  for (const auto& [key, member] : reals)
    if (a.*member != b.*member) return fmt::format("{} is {} there, {} here", key, a.*member, b.*member);
  if (a.integrator != b.integrator)
    return fmt::format("run.integrator is {} there, {} here", ToString(a.integrator), ToString(b.integrator));
  if (a.rkc_stages != b.rkc_stages) return fmt::format("run.rkc_stages is {} there, {} here", a.rkc_stages, b.rkc_stages);
  if (a.threads != b.threads) return fmt::format("run.threads is {} there, {} here", a.threads, b.threads);
  return "a run.* key differs";  // a field added to RunSettings without a name here
}

}  // namespace

double ShearLength(const RunConfig& config) { return ShearStrainCap(config.run, DeriveUnits(config).gammadot); }

std::string ContinuationProblem(const RunConfig& source, const RunConfig& target) {
  constexpr const char* kOnly = " (only run.strain and run.max_time may differ)";
  if (!(source.system == target.system)) return std::string("a system.* key differs") + kOnly;
  if (!(source.contact == target.contact)) return std::string("a contact.* key differs") + kOnly;
  if (!(source.friction == target.friction)) return std::string("a friction.* key differs") + kOnly;
  if (!(source.control == target.control)) return std::string("a control.* key differs") + kOnly;
  if (!(source.output == target.output)) return std::string("an output.* key differs") + kOnly;
  if (!(source.initial == target.initial)) return std::string("initial.from differs") + kOnly;
  if (std::string why = RunSettingsDifference(source.run, target.run); !why.empty()) return why + kOnly;
  const ShearSchedule from = MakeShearSchedule(source, DeriveUnits(source).gammadot);
  const ShearSchedule to = MakeShearSchedule(target, DeriveUnits(target).gammadot);
  if (!(to.strain_cap > from.strain_cap))
    return fmt::format("run.strain / run.max_time: this run shears {:g} strain, no more than the {:g} of the run "
                       "it would go on from",
                       to.strain_cap, from.strain_cap);
  if (to.checkpoint_interval != from.checkpoint_interval || to.target_check_every != from.target_check_every)
    return fmt::format("run.strain / run.max_time: the checkpoint interval, max(run.checkpoint_every, 1 % of the "
                       "shear), is {:g} strain here and {:g} there; checkpoints rebuild the neighbour list, so "
                       "the bits would differ from a straight run",
                       to.checkpoint_interval, from.checkpoint_interval);
  return "";
}

}  // namespace dst
