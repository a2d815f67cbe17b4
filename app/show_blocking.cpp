// dst show RUN.h5 --blocking: the blocking curves behind the summary's errors, level
// by level, and what a run would need for a curve that has not levelled off.
#include "show_blocking.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "dst/engine/blocking.hpp"
#include "dst/engine/run_file.hpp"
#include "run_in_progress.hpp"

namespace dst::app {
namespace {

// The summary's estimates, in the order `dst show` prints them.
constexpr const char* kBlockedEstimates[] = {"phi", "eta", "mu", "chi_f", "z", "pressure"};

// Why the curve did or did not converge, in words, with the strain a block spans
// and the samples a plateau needs (BlockingCurve::samples_needed).
std::string Verdict(const BlockingCurve& c, double strain_per_sample) {
  if (c.levels.empty()) return "fewer than 4 samples: no error estimate";
  const auto block = [&](std::size_t level) {
    return fmt::format("blocks of {} samples, {:.3g} strain", c.levels[level].block_size,
                       c.levels[level].block_size * strain_per_sample);
  };
  if (c.converged) return fmt::format("converged: plateau at level {} ({})", c.plateau, block(c.plateau));
  const std::string need = fmt::format("{} samples ({:.3g} strain measured)", c.samples_needed,
                                       static_cast<double>(c.samples_needed) * strain_per_sample);
  if (c.plateau_found)
    return fmt::format("not converged: the curve levels off at level {} ({}), but only {} blocks follow it "
                       "({} needed); the error is a lower bound, and that plateau counts from {} on",
                       c.plateau, block(c.plateau), c.samples >> (c.plateau + 1), kMinPlateauBlocks, need);
  return fmt::format("not converged: the curve still rises at its last level {} ({}); the error is a lower "
                     "bound, and a plateau counts from {} on at the earliest, more if it rises further out",
                     c.plateau, block(c.plateau), need);
}

}  // namespace

int ShowBlockingCommand(const std::string& path, bool json) {
  try {
    bool in_progress = false;
    const RunArchive run = ReadRunWithSummary(path, &in_progress);
    const RunSummary& s = run.summary;
    const double strain_per_sample =
        s.samples > 0 ? (s.strain - s.transient_strain) / static_cast<double>(s.samples) : 0.0;
    nlohmann::json out = {{"file", path}, {"samples", s.samples}, {"transient_strain", s.transient_strain},
                          {"strain_per_sample", strain_per_sample}, {"min_plateau_blocks", kMinPlateauBlocks},
                          {"in_progress", in_progress}};
    if (!json)
      fmt::print("{}: {}{} samples averaged from strain {:.3g} to {:.3g} ({:.3g} strain a sample); blocking as "
                 "Flyvbjerg & Petersen, a plateau counts with {} blocks after it (docs/physics.md, "
                 "\"Measurement\")\n",
                 path, in_progress ? "a run in progress (a checkpoint), the samples so far: " : "", s.samples,
                 s.transient_strain, s.strain, strain_per_sample, kMinPlateauBlocks);
    for (const char* name : kBlockedEstimates) {
      const BlockingCurve c = MeasuredBlocking(run, name);
      const std::string verdict = Verdict(c, strain_per_sample);
      if (json) {
        nlohmann::json levels = nlohmann::json::array();
        for (const auto& l : c.levels)
          levels.push_back({{"block_size", l.block_size}, {"blocks", l.blocks}, {"se", l.se}, {"se_err", l.se_err}});
        out["estimates"][name] = {{"err", c.err},
                                  {"converged", c.converged},
                                  {"plateau", c.plateau},
                                  {"plateau_found", c.plateau_found},
                                  {"samples_needed", c.samples_needed},
                                  {"levels", levels},
                                  {"verdict", verdict}};
        continue;
      }
      fmt::print("\n{}: error {:.3g}, {}\n  level  block  blocks  strain/block  se         se_err\n", name, c.err,
                 verdict);
      for (std::size_t l = 0; l < c.levels.size(); ++l) {
        const auto& v = c.levels[l];
        fmt::print("  {:>5}  {:>5}  {:>6}  {:>12.3g}  {:<9.3g}  {:.2g}{}\n", l, v.block_size, v.blocks,
                   v.block_size * strain_per_sample, v.se, v.se_err, l != c.plateau ? ""
                                                                    : c.plateau_found ? "  <- plateau"
                                                                                      : "  <- last level, no plateau");
      }
    }
    if (json) fmt::print("{}\n", out.dump());
    return kExitOk;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dst show: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace dst::app
