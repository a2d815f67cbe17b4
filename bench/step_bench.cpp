// Google Benchmark view of the hot loop on the reference scene (same code as `dst bench`).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <string>

#include "dst/engine/step_benchmark.hpp"

namespace {

const dst::RunArchive& Scene(int n) {
  static std::map<int, dst::RunArchive> scenes;
  auto it = scenes.find(n);
  if (it == scenes.end()) {
    const std::string dir =
        (std::filesystem::temp_directory_path() / ("dst-gbench-n" + std::to_string(n))).string();
    std::filesystem::remove_all(dir);
    it = scenes.emplace(n, dst::PrepareScene(dst::ReferenceScene(n), dir)).first;
  }
  return it->second;
}

void BM_ShearStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const dst::RunConfig config = dst::ReferenceScene(n);
  const dst::RunArchive& scene = Scene(n);
  const long steps = 1000;
  double ns = 0.0;
  for (auto _ : state) {
    const dst::StepTiming t = dst::TimeSteps(config, scene, steps, threads);
    ns = t.ns_per_particle_step;
    state.SetIterationTime(t.seconds);
    state.counters["steps_per_strain"] = t.steps_per_strain;
  }
  state.counters["ns_per_particle_step"] = ns;
}
BENCHMARK(BM_ShearStep)
    ->ArgsProduct({{256, 948, 4096, 16384}, {1, 2}})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
