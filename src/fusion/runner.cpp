#include "fusion/runner.hpp"

#include "fusion/relative_motion.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "core/multilateration.hpp"
#include "fusion/health.hpp"
#include "fusion/heading_hypotheses.hpp"
#include "fusion/planar_stream.hpp"
#include "fusion/relative_motion.hpp"
#include "fusion/process_noise.hpp"
#include "fusion/smoother.hpp"
#include "fusion/start_fix.hpp"

namespace fusionmap::fusion {

namespace {

using Engine = FusionEngine<PlanarMotionModel>;
using S = PlanarState;

/// Sets each sample's relative-motion covariance from `cross` (entry k: Cov(e_k-1, e_k)) and the
/// covariances it goes with: `P_at` (the filter's at the states the cross-covariances were
/// carried between), or the samples' own. Only samples that `winner`, the final filter, gave
/// with the one before them get one: the others' states are another hypothesis's.
void attach_relative(std::vector<FusedSample>& samples, const std::vector<PlanarMat>& cross,
                     const std::vector<PlanarMat>* P_at, int winner) {
  for (std::size_t k = 1; k < samples.size() && k < cross.size(); ++k) {
    const FusedSample& a = samples[k - 1];
    FusedSample& b = samples[k];
    b.has_relative = a.hypothesis == winner && b.hypothesis == winner;
    if (!b.has_relative) continue;
    const PlanarMat& Pa = P_at ? (*P_at)[k - 1] : a.P;
    const PlanarMat& Pb = P_at ? (*P_at)[k] : b.P;
    b.rel_cov = relative_pose_covariance(a.x.head<3>(), b.x.head<3>(), Pa.topLeftCorner<3, 3>(),
                                         Pb.topLeftCorner<3, 3>(), cross[k].topLeftCorner<3, 3>());
  }
}

}  // namespace

FusionRun run_fusion(const Dataset& d, const FusionConfig& given, const RunOptions& opt) {
  // finalize() fills what was left empty and checks every value; on a finalised config it changes
  // nothing. Taking a config straight from default_fusion_config() used to index an empty state.
  FusionConfig cfg = given;
  cfg.finalize();
  FusionRun run;
  std::vector<Measurement> ms = make_measurements(d, cfg, run.preprocess);
  if (ms.empty()) throw Error("fusion: the dataset gives no measurement to fuse (every sensor empty or disabled)");
  if (!opt.arrival_order) std::stable_sort(ms.begin(), ms.end(), process_before);
  run.sensors = sensor_set(cfg, d);
  if (cfg.initialize_from_ips && run.sensors.absolute_position() &&
      std::none_of(ms.begin(), ms.end(), [](const Measurement& m) { return m.sensor == kSensorIps; })) {
    throw Error("fusion: initialize_from_ips is set but the dataset has no valid IPS fix or range");
  }

  PlanarStream stream(cfg, opt, run.sensors.absolute_position(), ms.size());
  stream.set_lookahead(&ms);
  const auto wall0 = std::chrono::steady_clock::now();
  for (const Measurement& m : ms) stream.push(m);
  stream.finish();
  run.t_init = stream.t_init();
  run.start = stream.start();
  run.process_noise_note = stream.process_noise_note();
  run.measurements = stream.measurements();
  run.before_init = stream.before_init();
  run.health = stream.health();
  run.filtered = stream.outputs();
  const HeadingHypotheses& hyp = stream.hypotheses();
  run.health.resets = hyp.best().resets();
  if (const RangeMixture* mx = hyp.best().range_mixture()) {
    const auto& a = mx->component(0);
    const auto& b = mx->component(1);
    run.range_mixture = fmt::format(
        "range error mixture after {} refits: line of sight {:.0f}% mean {:+.3f} m std {:.3f} m; non-line-of-sight "
        "{:.0f}% mean {:+.3f} m std {:.3f} m",
        mx->refits(), 100 * a.weight, a.mean, std::sqrt(a.var), 100 * b.weight, b.mean, std::sqrt(b.var));
  }
  if (const RangeScaleEstimator* sc = hyp.best().range_scale()) {
    run.range_scale = sc->scale();
    run.range_scale_note =
        sc->refits() > 0
            ? fmt::format("range scale estimated online: {:.5f} after {} refits ({} ranges in the last)", sc->scale(),
                          sc->refits(), sc->used())
            : fmt::format("range scale: no online estimate, {} ranges left the history where the first fit needs {} "
                          "(ips.online_scale.min_samples); the ranges were fused without it",
                          sc->held(), sc->min_samples());
  }
  const Engine& engine = hyp.best();
  run.heading_hypotheses_left = hyp.alive();
  run.heading_decided_at = hyp.decided_at();
  run.heading_hypothesis = hyp.best_index();
  run.stats = engine.stats();
  run.decisions = engine.decisions();
  std::vector<double> times;
  times.reserve(run.filtered.size());
  for (const FusedSample& f : run.filtered) times.push_back(f.t);
  if (opt.relative_motion) {
    std::vector<PlanarMat> P_at;
    const auto cross = filtered_cross_covariances<PlanarMotionModel>(engine.records(), engine.ekf().Q(), engine.ekf().P(),
                                                                     engine.time(), times, &P_at);
    attach_relative(run.filtered, cross, &P_at, run.heading_hypothesis);
  }
  if (opt.smooth) {
    std::vector<PlanarMat> lag_one;
    const auto sm = rts_smooth_at<PlanarMotionModel>(engine.records(), engine.ekf().Q(), engine.ekf().x(),
                                                     engine.ekf().P(), engine.time(), times,
                                                     opt.relative_motion ? &lag_one : nullptr);
    run.smoothed = run.filtered;
    for (std::size_t i = 0; i < sm.size(); ++i) {
      run.smoothed[i].x = sm[i].x;
      run.smoothed[i].P = sm[i].P;
    }
    if (opt.relative_motion) attach_relative(run.smoothed, lag_one, nullptr, run.heading_hypothesis);
  }
  run.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return run;
}

Trajectory to_trajectory(const std::vector<FusedSample>& samples) {
  Trajectory t;
  t.reserve(samples.size());
  for (const FusedSample& s : samples) {
    StampedPose p;
    p.t = s.t;
    p.p = {s.x[S::kX], s.x[S::kY], 0.0};
    p.q = quat_from_yaw(s.x[S::kYaw]);
    t.push_back(p);
  }
  return t;
}

std::string format_diagnostics(const std::vector<FusedSample>& samples) {
  static const char* units[S::kDim] = {"m", "m", "rad", "mps", "mps", "radps", "mps2", "mps2", "radps", "sprad"};
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out, "# timed_out bits: 1 ips, 2 wheels, 4 imu_gyro, 8 imu_accel, 16 vo, 32 no sensor within sensor_timeout\n");
  fmt::format_to(out, "t_s");
  for (int i = 0; i < S::kDim; ++i) fmt::format_to(out, ",{}_{}", S::kNames[i], units[i]);
  for (int i = 0; i < S::kDim; ++i) fmt::format_to(out, ",std_{}_{}", S::kNames[i], units[i]);
  fmt::format_to(out, ",cov_x_y_m2,timed_out,healthy");
  for (const auto& n : kPlanarSensorNames) fmt::format_to(out, ",{}_accepted,{}_rejected", n, n);
  // The relative-motion covariance, when any sample has it (rel_ok 0: this one has not).
  const bool relative = std::any_of(samples.begin(), samples.end(), [](const FusedSample& s) { return s.has_relative; });
  if (relative) fmt::format_to(out, ",rel_ok,rel_cov_x_x_m2,rel_cov_x_y_m2,rel_cov_x_yaw_mrad,rel_cov_y_y_m2,rel_cov_y_yaw_mrad,rel_cov_yaw_yaw_rad2");
  fmt::format_to(out, "\n");
  for (const FusedSample& s : samples) {
    fmt::format_to(out, "{:.6f}", s.t);
    for (int i = 0; i < S::kDim; ++i) fmt::format_to(out, ",{:.9g}", s.x[i]);
    for (int i = 0; i < S::kDim; ++i) fmt::format_to(out, ",{:.6g}", std::sqrt(std::max(s.P(i, i), 0.0)));
    fmt::format_to(out, ",{:.6g},{},{:d}", s.P(S::kX, S::kY), s.timed_out, s.healthy ? 1 : 0);
    for (std::size_t k = 0; k < s.accepted.size(); ++k) fmt::format_to(out, ",{},{}", s.accepted[k], s.rejected[k]);
    if (relative) {
      const Eigen::Matrix3d& R = s.rel_cov;
      fmt::format_to(out, ",{:d},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}", s.has_relative ? 1 : 0, R(0, 0), R(0, 1), R(0, 2), R(1, 1), R(1, 2), R(2, 2));
    }
    fmt::format_to(out, "\n");
  }
  return fmt::to_string(b);
}

}  // namespace fusionmap::fusion
