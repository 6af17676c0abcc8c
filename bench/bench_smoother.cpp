// What `fuse --smooth` costs over plain `fuse`: run_fusion on the paper_v030_w078 dataset (seed 1,
// 30,410 measurements, arrival order with its rollbacks), without and with the RTS smoother, and
// the smoother's backward pass alone. Target: smoothing at most doubles the fusion time.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/heap.hpp"
#include "fusion/preprocess.hpp"
#include "fusion/runner.hpp"
#include "fusion/smoother.hpp"
#include "sim/simulator.hpp"

namespace fusionmap::fusion {

namespace {
// The benchmarks run with the CLI's heap settings, so that they time what the commands do: without
// them the smoother's records are mapped afresh in every run and each page faults on its first
// touch (BM_SmoothingCostRatio 2.26-2.39x with 55,000 faults, against 1.58-1.65x with 16,600;
// 2026-12-18, docs/fusion.md "Smoothing").
[[maybe_unused]] const bool heap_set = keep_large_buffers_in_heap();

const Dataset& paper_dataset() {
  static const Dataset d = simulate(load_scenario(resolve_scenario("paper_v030_w078")), 1).dataset;
  return d;
}

FusionConfig paper_config() {
  FusionConfig cfg = default_fusion_config();
  cfg.finalize();
  return cfg;
}
}  // namespace

/// Arg 0: plain fusion; arg 1: with the smoother. The time includes preprocessing, as the
/// command's does.
static void BM_RunFusion(benchmark::State& state) {
  const Dataset& d = paper_dataset();
  const FusionConfig cfg = paper_config();
  RunOptions ro;
  ro.smooth = state.range(0) != 0;
  long n = 0;
  for (auto _ : state) {
    const FusionRun run = run_fusion(d, cfg, ro);
    benchmark::DoNotOptimize(run.filtered.back().x);
    n += run.measurements;
  }
  state.counters["measurements_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RunFusion)->ArgName("smooth")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

/// Plain and smoothing runs back to back in every iteration, so that the ratio is measured in the
/// same moments of this VM's drifting speed (rates from separate runs cannot be divided).
static void BM_SmoothingCostRatio(benchmark::State& state) {
  const Dataset& d = paper_dataset();
  const FusionConfig cfg = paper_config();
  RunOptions plain, smooth;
  smooth.smooth = true;
  double t_plain = 0, t_smooth = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const FusionRun a = run_fusion(d, cfg, plain);
    const auto t1 = std::chrono::steady_clock::now();
    const FusionRun b = run_fusion(d, cfg, smooth);
    const auto t2 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(a.filtered.back().x);
    benchmark::DoNotOptimize(b.smoothed.back().x);
    t_plain += std::chrono::duration<double>(t1 - t0).count();
    t_smooth += std::chrono::duration<double>(t2 - t1).count();
  }
  state.counters["plain_ms"] = 1e3 * t_plain / static_cast<double>(state.iterations());
  state.counters["smooth_ms"] = 1e3 * t_smooth / static_cast<double>(state.iterations());
  state.counters["ratio"] = t_smooth / t_plain;
}
BENCHMARK(BM_SmoothingCostRatio)->Unit(benchmark::kMillisecond);

/// The backward pass alone, over the predict records of the same run fed in time order, with the
/// smoothed state kept at the 10 Hz output times.
static void BM_RtsBackwardPass(benchmark::State& state) {
  const Dataset& d = paper_dataset();
  const FusionConfig cfg = paper_config();
  PreprocessReport rep;
  std::vector<Measurement> ms = make_measurements(d, cfg, rep);
  std::stable_sort(ms.begin(), ms.end(), process_before);
  Ekf<PlanarMotionModel> f;
  Mat<PlanarState::kDim> P0 = Mat<PlanarState::kDim>::Zero(), Q = P0;
  for (int i = 0; i < PlanarState::kDim; ++i) {
    P0(i, i) = cfg.initial_estimate_covariance[i];
    Q(i, i) = cfg.process_noise_covariance[i];
  }
  Vec<PlanarState::kDim> x0 = Vec<PlanarState::kDim>::Zero();
  x0[0] = 1.5;
  x0[1] = 1.2;
  f.reset(x0, P0, ms.front().t);
  f.set_process_noise(Q);
  std::vector<PredictRecord<PlanarState::kDim>> records;
  f.record_to(&records);
  for (const Measurement& m : ms) {
    f.predict_to(m.t);
    f.correct(m, 6.0);
  }
  std::vector<double> times;
  for (double t = std::ceil(ms.front().t * 10) / 10; t <= f.time(); t += 0.1) times.push_back(t);
  for (auto _ : state) {
    const auto sm = rts_smooth_at<PlanarMotionModel>(records, f.Q(), f.x(), f.P(), f.time(), times);
    benchmark::DoNotOptimize(sm.back().x);
  }
  state.counters["records"] = static_cast<double>(records.size());
  state.counters["records_per_s"] =
      benchmark::Counter(static_cast<double>(records.size() * state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RtsBackwardPass)->Unit(benchmark::kMillisecond);

}  // namespace fusionmap::fusion
