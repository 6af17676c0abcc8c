// ATE with SE(3) alignment on 10^6 poses (target: under 1 s), association included.
#include <benchmark/benchmark.h>

#include <cmath>

#include "core/angles.hpp"
#include "core/rng.hpp"
#include "eval/metrics.hpp"

namespace fusionmap {

static void BM_AteSe3MillionPoses(benchmark::State& state) {
  const std::size_t n = 1000000;
  Trajectory gt(n), est(n);
  Rng r(1);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = 1e-4 * static_cast<double>(i);
    gt[i] = {0.01 * static_cast<double>(i), {3 * std::cos(a), 2 * std::sin(a), 0.1 * std::sin(7 * a)}, quat_from_yaw(a)};
    est[i] = gt[i];
    est[i].p += Eigen::Vector3d(r.normal(), r.normal(), r.normal()) * 0.01;
  }
  AteOptions opt;
  opt.align = AlignMode::kSE3;
  for (auto _ : state) {
    const AteResult res = compute_ate(gt, est, opt);
    benchmark::DoNotOptimize(res.translation_m.rmse);
  }
  state.counters["poses_per_s"] = benchmark::Counter(static_cast<double>(n * state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_AteSe3MillionPoses)->Unit(benchmark::kMillisecond);

}  // namespace fusionmap
