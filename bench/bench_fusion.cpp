// Filter throughput on one core.
//  - Planar: predict + correct per measurement over a real IPS / wheel / IMU mix from a simulated
//    paper run (target: >= 1,000,000 measurements per second).
//  - Full3D: predict + correct with robot_localization-like inputs: an IMU message as its three
//    parts (orientation, angular velocity, linear acceleration; 3 variables each, as
//    robot_localization splits it, all at the message's stamp, so the second and third only
//    correct) and a 4-variable wheel twist. robot_localization's EKF core takes about 13 us
//    per predict + correct on these machines; the target is 10x that rate. For a ratio measured
//    in the same run, BM_Full3DRobotLocalizationCore runs that core's work on the same stream and
//    BM_Full3DRobotLocalizationArithmetic only its dense arithmetic (robot_localization_core.hpp).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>

#include "core/rng.hpp"
#include "fusion/ekf.hpp"
#include "fusion/engine.hpp"
#include "fusion/preprocess.hpp"
#include "fusion/simd_kernels.hpp"
#include "robot_localization_core.hpp"
#include "sim/simulator.hpp"

namespace fusionmap::fusion {

namespace {
std::vector<Measurement> paper_mix() {
  const SimulationResult sim = simulate(load_scenario(resolve_scenario("paper_v030_w078")), 1);
  FusionConfig cfg = default_fusion_config();
  cfg.finalize();
  PreprocessReport rep;
  std::vector<Measurement> ms = make_measurements(sim.dataset, cfg, rep);
  std::stable_sort(ms.begin(), ms.end(), process_before);
  return ms;
}

template <class Model>
Ekf<Model> fresh_filter(const Vec<Model::N>& x0, double t0) {
  Ekf<Model> f;
  f.reset(x0, Mat<Model::N>::Identity() * 0.1, t0);
  f.set_process_noise(Mat<Model::N>::Identity() * 0.01);
  return f;
}
}  // namespace

/// Arg 1: the AVX2 kernels when the CPU has them (the default); arg 0: the portable kernels.
class SimdChoice {
 public:
  explicit SimdChoice(const benchmark::State& state) { simd::set_simd_enabled(state.range(0) != 0); }
  ~SimdChoice() { simd::set_simd_enabled(true); }
};

static void BM_PlanarEkfPredictCorrect(benchmark::State& state) {
  const std::vector<Measurement> ms = paper_mix();
  Vec<PlanarState::kDim> x0 = Vec<PlanarState::kDim>::Zero();
  x0[0] = 1.5;
  x0[1] = 1.2;
  std::size_t n = 0;
  for (auto _ : state) {
    Ekf<PlanarMotionModel> f = fresh_filter<PlanarMotionModel>(x0, ms.front().t);
    for (const Measurement& m : ms) {
      f.predict_to(m.t);
      benchmark::DoNotOptimize(f.correct(m, 4.0));
    }
    n += ms.size();
  }
  state.counters["measurements_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlanarEkfPredictCorrect)->Unit(benchmark::kMillisecond);

// The same mix through the full engine: history, snapshots and out-of-order handling included.
static void BM_PlanarEngineInOrder(benchmark::State& state) {
  const std::vector<Measurement> ms = paper_mix();
  EngineOptions o;
  o.sensor_names = kPlanarSensorNames;
  o.rejection_threshold = {4.0, 6.0, 8.0, 8.0};
  std::size_t n = 0;
  for (auto _ : state) {
    FusionEngine<PlanarMotionModel> e(o);
    Vec<PlanarState::kDim> x0 = Vec<PlanarState::kDim>::Zero();
    x0[0] = 1.5;
    x0[1] = 1.2;
    e.initialize(x0, Mat<PlanarState::kDim>::Identity() * 0.1, Mat<PlanarState::kDim>::Identity() * 0.01, ms.front().t);
    for (const Measurement& m : ms) benchmark::DoNotOptimize(e.push(m));
    n += ms.size();
  }
  state.counters["measurements_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlanarEngineInOrder)->Unit(benchmark::kMillisecond);

static void BM_Full3DEkfPredictCorrect(benchmark::State& state) {
  const SimdChoice simd_choice(state);
  const std::vector<Measurement> ms = bench::full3d_stream(20000);
  std::size_t n = 0;
  for (auto _ : state) {
    Ekf<Full3DMotionModel> f = fresh_filter<Full3DMotionModel>(Vec<15>::Zero(), 0.0);
    for (const Measurement& m : ms) {
      f.predict_to(m.t);
      benchmark::DoNotOptimize(f.correct(m, kNoGate));
    }
    n += ms.size();
  }
  state.counters["predict_correct_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Full3DEkfPredictCorrect)->Unit(benchmark::kMillisecond)->ArgName("avx2")->Arg(1)->Arg(0);

// The same stream through the robot_localization reference (robot_localization_core.hpp): run
// next to BM_Full3DEkfPredictCorrect, the ratio of the rates is the speed-up on this machine now.
static void BM_Full3DRobotLocalizationArithmetic(benchmark::State& state) {
  const std::vector<Measurement> ms = bench::full3d_stream(20000);
  std::size_t n = 0;
  for (auto _ : state) {
    bench::RobotLocalizationCore f(bench::RobotLocalizationCore::Level::kArithmetic);
    for (const Measurement& m : ms) {
      f.predict_to(m.t);
      f.correct(m);
    }
    benchmark::DoNotOptimize(f.x().data());
    n += ms.size();
  }
  state.counters["predict_correct_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Full3DRobotLocalizationArithmetic)->Unit(benchmark::kMillisecond);

static void BM_Full3DRobotLocalizationCore(benchmark::State& state) {
  const std::vector<bench::FullSizeMeasurement> ms = bench::to_full_size(bench::full3d_stream(20000));
  std::size_t n = 0;
  for (auto _ : state) {
    bench::RobotLocalizationCore f(bench::RobotLocalizationCore::Level::kFullCore);
    for (const bench::FullSizeMeasurement& m : ms) {
      f.predict_to(m.t);
      f.correct(m);
    }
    benchmark::DoNotOptimize(f.x().data());
    n += ms.size();
  }
  state.counters["predict_correct_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Full3DRobotLocalizationCore)->Unit(benchmark::kMillisecond);

// The speed-up itself, robust to this VM's drifting speed: each iteration runs our 3D filter and
// then the robot_localization core over the same stream, back to back, and the counters compare
// the summed times. Arg 1/0 as above: our AVX2 or portable kernels (the core is always built for
// baseline x86-64, as robot_localization's binary packages are).
static void BM_Full3DSpeedupOverRobotLocalizationCore(benchmark::State& state) {
  const SimdChoice simd_choice(state);
  const std::vector<Measurement> ms = bench::full3d_stream(20000);
  const std::vector<bench::FullSizeMeasurement> full = bench::to_full_size(ms);
  double ours_s = 0.0, core_s = 0.0;
  using Clock = std::chrono::steady_clock;
  for (auto _ : state) {
    const Clock::time_point t0 = Clock::now();
    Ekf<Full3DMotionModel> f = fresh_filter<Full3DMotionModel>(Vec<15>::Zero(), 0.0);
    for (const Measurement& m : ms) {
      f.predict_to(m.t);
      benchmark::DoNotOptimize(f.correct(m, kNoGate));
    }
    const Clock::time_point t1 = Clock::now();
    bench::RobotLocalizationCore core(bench::RobotLocalizationCore::Level::kFullCore);
    for (const bench::FullSizeMeasurement& m : full) {
      core.predict_to(m.t);
      core.correct(m);
    }
    benchmark::DoNotOptimize(core.x().data());
    const Clock::time_point t2 = Clock::now();
    ours_s += std::chrono::duration<double>(t1 - t0).count();
    core_s += std::chrono::duration<double>(t2 - t1).count();
  }
  const double n = static_cast<double>(state.iterations() * ms.size());
  state.counters["ours_per_s"] = n / ours_s;
  state.counters["core_per_s"] = n / core_s;
  state.counters["speedup"] = core_s / ours_s;
}
BENCHMARK(BM_Full3DSpeedupOverRobotLocalizationCore)->Unit(benchmark::kMillisecond)->ArgName("avx2")->Arg(1)->Arg(0);

}  // namespace fusionmap::fusion
