// Google Benchmark view of the hot loop on the reference scene (same code as `dst bench`).
// As `dst bench` measures in rounds, this binary repeats every benchmark 3 times
// with the repetitions of all sizes and thread counts interleaved in random order,
// unless its command line says otherwise (--benchmark_repetitions=R,
// --benchmark_enable_random_interleaving=false): back to back, a slow minute of a
// shared machine would land on one size only.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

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
  double ns = 0.0, ns_per_pair = 0.0;
  for (auto _ : state) {
    const dst::StepTiming t = dst::TimeSteps(config, scene, steps, threads);
    ns = t.ns_per_particle_step;
    ns_per_pair = t.ns_per_pair_step;
    state.SetIterationTime(t.seconds);
    state.counters["steps_per_strain"] = t.steps_per_strain;
  }
  state.counters["ns_per_particle_step"] = ns;
  state.counters["ns_per_pair_step"] = ns_per_pair;  // per pair in the neighbour list
}
BENCHMARK(BM_ShearStep)
    ->ArgsProduct({{256, 948, 4096, 16384}, {1, 2}})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  // The defaults first, so that the same flags given on the command line win.
  std::vector<char*> args{argv[0]};
  std::string repetitions = "--benchmark_repetitions=3";
  std::string interleave = "--benchmark_enable_random_interleaving=true";
  args.push_back(repetitions.data());
  args.push_back(interleave.data());
  for (int k = 1; k < argc; ++k) args.push_back(argv[k]);
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  if (benchmark::ReportUnrecognizedArguments(count, args.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
