#include <gtest/gtest.h>

#include <cstdio>

#include "dst/engine/simulation.hpp"
#include "test_util.hpp"

namespace dst {
namespace {

TEST(Smoke, SmallPressureRunProducesSaneSummary) {
  RunConfig c = testing::SmallPressureRun();
  Provenance prov;
  prov.config_hash = "smoke";
  RunOptions opt;
  opt.output_dir = testing::TempDir("smoke");
  opt.progress_interval_seconds = 0.0;
  opt.on_progress = [](const Progress& p) {
    std::fprintf(stderr, "%s strain %.3f/%.3f phi %.4f eta %.2f step %ld\n", ToString(p.phase), p.strain,
                 p.strain_target, p.phi, p.eta, p.step);
  };
  RunSummary s = RunSimulation(c, prov, opt);
  std::fprintf(stderr, "term %s %s\nphi %.4f+-%.4f eta %.3f+-%.3f mu %.3f+-%.3f chi %.3f z %.2f P %.3f+-%.3f slope %.3f steps %ld wall %.2f s transient %.2f\n",
               ToString(s.termination), s.message.c_str(), s.phi.value, s.phi.err, s.eta.value, s.eta.err,
               s.mu.value, s.mu.err, s.chi_f.value, s.z.value, s.pressure.value, s.pressure.err,
               s.velocity_slope, s.steps, s.wall_seconds, s.transient_strain);
  EXPECT_EQ(s.termination, Termination::kCompleted);
}

}  // namespace
}  // namespace dst
