// Simulating a 60 s paper scenario without images (target: under 1 s).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "sim/simulator.hpp"

namespace fusionmap {

static void BM_SimulatePaperScenario60s(benchmark::State& state) {
  const Scenario sc = load_scenario(resolve_scenario("paper_v030_w078"));
  uint64_t seed = 1;
  for (auto _ : state) {
    SimulationResult r = simulate(sc, seed++);
    benchmark::DoNotOptimize(r.dataset.imu.data());
  }
  state.counters["sim_seconds_per_wall_second"] =
      benchmark::Counter(sc.duration_s * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulatePaperScenario60s)->Unit(benchmark::kMillisecond);

static void BM_SimulateAndWritePaperScenario60s(benchmark::State& state) {
  const std::string path = resolve_scenario("paper_v030_w078");
  const Scenario sc = load_scenario(path);
  const std::string dir = (std::filesystem::temp_directory_path() / "fusionmap_bench_sim").string();
  for (auto _ : state) write_simulation(dir, simulate(sc, 1), path, 1);
}
BENCHMARK(BM_SimulateAndWritePaperScenario60s)->Unit(benchmark::kMillisecond);

}  // namespace fusionmap
