// The health monitor (fusion/health.hpp): a filter that is lost, inconsistent, unbounded or
// physically impossible says so, is re-localised, and never passes for healthy.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/error.hpp"
#include "fusion/engine.hpp"
#include "fusion/health.hpp"
#include "fusion_test_util.hpp"

namespace fusionmap::fusion {
namespace {

using S = PlanarState;
using V = Vec<S::kDim>;
using M = Mat<S::kDim>;

CorrectResult gated() {
  CorrectResult r;
  r.reason = Rejection::kGate;
  r.nis = 100;
  r.dim = 1;
  return r;
}

CorrectResult accepted(double nis) {
  CorrectResult r;
  r.accepted = true;
  r.nis = nis;
  r.dim = 1;
  return r;
}

HealthConfig small_window() {
  HealthConfig c;
  c.window = 10;
  return c;
}

TEST(Health, LostWhenMoreThanTheShareOfAWindowIsGatedEvenWithAcceptsBetween) {
  HealthMonitor h(small_window(), 0, true);
  const V x = V::Zero();
  const M P = M::Identity() * 0.01;
  // Two gated, one accepted: never 12 in a row, but 2/3 of the window.
  std::vector<HealthIssue> found;
  for (int i = 0; i < 30; ++i) {
    const HealthIssue issue = h.update<S>(0, i % 3 == 2 ? accepted(1) : gated(), x, P);
    if (issue != HealthIssue::kNone) found.push_back(issue);
  }
  // Once after the first full window, then again after each new full window while still lost.
  ASSERT_EQ(found.size(), 3u);
  EXPECT_EQ(found.front(), HealthIssue::kLost);
  EXPECT_FALSE(h.healthy());
  EXPECT_NE(h.detail().find("gated"), std::string::npos);
}

TEST(Health, HealthyAgainOnlyAfterAFullWindowPasses) {
  HealthMonitor h(small_window(), 0, true);
  const V x = V::Zero();
  const M P = M::Identity() * 0.01;
  for (int i = 0; i < 10; ++i) h.update<S>(0, gated(), x, P);
  EXPECT_FALSE(h.healthy());
  h.restart();
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(h.update<S>(0, accepted(1), x, P), HealthIssue::kNone);
    EXPECT_FALSE(h.healthy()) << i;
  }
  h.update<S>(0, accepted(1), x, P);
  EXPECT_TRUE(h.healthy());
  // Measurements of another sensor do not fill the absolute window.
  HealthMonitor other(small_window(), 0, true);
  for (int i = 0; i < 30; ++i) EXPECT_EQ(other.update<S>(1, gated(), x, P), HealthIssue::kNone);
  EXPECT_TRUE(other.healthy());
}

TEST(Health, InconsistentWhenTheAcceptedNisIsFarAboveItsDof) {
  HealthMonitor h(small_window(), 0, true);
  const V x = V::Zero();
  const M P = M::Identity() * 0.01;
  HealthIssue first = HealthIssue::kNone;
  for (int i = 0; i < 10 && first == HealthIssue::kNone; ++i) first = h.update<S>(0, accepted(15), x, P);
  EXPECT_EQ(first, HealthIssue::kInconsistent);
  HealthMonitor ok(small_window(), 0, true);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(ok.update<S>(0, accepted(3), x, P), HealthIssue::kNone);
}

TEST(Health, StateChecksFireAtOnce) {
  const M P = M::Identity() * 0.01;
  V fast = V::Zero();
  fast[S::kVx] = 6.0;
  HealthMonitor a(HealthConfig{}, 0, true);
  EXPECT_EQ(a.update<S>(1, accepted(1), fast, P), HealthIssue::kSpeed);
  V spin = V::Zero();
  spin[S::kVyaw] = -25.0;
  HealthMonitor b(HealthConfig{}, 0, true);
  EXPECT_EQ(b.update<S>(1, accepted(1), spin, P), HealthIssue::kYawRate);
  M wide = P;
  wide(S::kY, S::kY) = 16.0;
  HealthMonitor c(HealthConfig{}, 0, true);
  EXPECT_EQ(c.update<S>(1, accepted(1), V::Zero(), wide), HealthIssue::kCovariance);
  HealthMonitor dead_reckoning(HealthConfig{}, 0, false);  // No absolute sensor: P grows by design.
  EXPECT_EQ(dead_reckoning.update<S>(1, accepted(1), V::Zero(), wide), HealthIssue::kNone);
  V nan = V::Zero();
  nan[S::kX] = std::nan("");
  HealthMonitor d(HealthConfig{}, 0, true);
  EXPECT_EQ(d.update<S>(1, accepted(1), nan, P), HealthIssue::kNotFinite);
  HealthConfig off;
  off.enabled = false;
  HealthMonitor e(off, 0, true);
  EXPECT_EQ(e.update<S>(1, accepted(1), fast, P), HealthIssue::kNone);
  EXPECT_TRUE(e.healthy());
}

TEST(Health, ConfigValuesOutOfRangeNameTheirKey) {
  HealthConfig c;
  c.window = 2;
  try {
    c.check("cfg.yaml");
    FAIL() << "window 2 accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("health.window"), std::string::npos) << e.what();
  }
  c = HealthConfig{};
  c.max_gated_fraction = 1.5;
  EXPECT_THROW(c.check("cfg.yaml"), ConfigError);
  c = HealthConfig{};
  c.max_speed_mps = 0;
  EXPECT_THROW(c.check("cfg.yaml"), ConfigError);
}

Measurement direct(double t, int index, double z, double var, uint64_t seq) {
  Measurement m;
  m.t = m.t_arrival = t;
  m.sensor = 0;
  m.seq = seq;
  m.kind = MeasKind::kDirect;
  m.z.resize(1);
  m.z[0] = z;
  m.R = MeasMat::Identity(1, 1) * var;
  m.index[0] = index;
  return m;
}

Measurement reset_x(double t, double x, double var) {
  Measurement m;
  m.t = m.t_arrival = t;
  m.sensor = 0;
  m.channel = -1;
  m.kind = MeasKind::kReset;
  m.z.resize(2);
  m.z << x, std::nan("");
  m.R = MeasMat::Zero(2, 2);
  m.R(0, 0) = var;
  m.R(1, 1) = 0.25;
  m.index[0] = S::kX;
  m.index[1] = S::kYaw;
  return m;
}

TEST(Health, AResetGoesThroughTheHistoryAndSurvivesAReplay) {
  EngineOptions o;
  o.sensor_names = {"ips"};
  o.history_length_s = 5.0;
  FusionEngine<PlanarMotionModel> e(o);
  M P0 = M::Identity() * 0.01;
  e.initialize(V::Zero(), P0, M::Identity() * 1e-6, 0.0);
  e.push(direct(0.5, S::kX, 0.0, 1e-4, 0));
  ASSERT_TRUE(e.push(reset_x(1.0, 3.0, 0.04)).accepted);
  EXPECT_EQ(e.resets(), 1);
  EXPECT_NEAR(e.ekf().x()[S::kX], 3.0, 1e-9);
  EXPECT_NEAR(e.ekf().P()(S::kX, S::kX), 0.04, 1e-9);
  EXPECT_NEAR(e.ekf().P()(S::kYaw, S::kYaw), 0.25, 1e-9);
  EXPECT_EQ(e.ekf().P()(S::kX, S::kVx), 0.0);
  EXPECT_EQ(e.stats()[0].accepted, 1) << "a reset is no sensor's measurement";
  // A late measurement before the reset: rolled back, replayed, and the reset still wins.
  e.push(direct(0.8, S::kX, 0.1, 1e-4, 1));
  EXPECT_EQ(e.resets(), 1);
  EXPECT_NEAR(e.ekf().x()[S::kX], 3.0, 1e-9);
  EXPECT_EQ(e.stats()[0].replays, 1);
  // A reset naming a state the model does not have is refused, not applied.
  Measurement bad = reset_x(1.5, 1.0, 0.04);
  bad.index[0] = 99;
  EXPECT_FALSE(e.push(bad).accepted);
  EXPECT_EQ(e.resets(), 1);
}

double error_after(const test::FusedResult& r, double t0) {
  double worst = 0;
  for (std::size_t i = 0; i < r.ate.t.size(); ++i)
    if (r.ate.t[i] > t0) worst = std::max(worst, r.ate.translation_errors_m[i]);
  return worst;
}

// The issue's case: a wheelbase wrong by 2x and a start 3 m off (not taken from the IPS), alone
// and together. The wheelbase matters only where the wheels' yaw rate is fused: without the
// IMU (with it, the reference config takes the yaw rate from the gyro alone). Each run either converges (healthy throughout, small error at the end) or says
// so (a health failure, unhealthy rows); a large error with a clean health report is the one
// outcome that fails.
TEST(Health, AWrongWheelbaseOrStartEitherConvergesOrSaysSo) {
  using namespace fusionmap::test;
  const Scenario sc = builtin("paper_v030_w078");
  struct Case {
    const char* name;
    double wheelbase_factor;
    bool start_off;
    bool imu;
  };
  for (const Case c : {Case{"wheelbase x2", 2.0, false, false}, Case{"start 3 m off", 1.0, true, true},
                       Case{"both", 2.0, true, false}}) {
    SimulationResult sim = simulate(sc, 3);
    sim.dataset.calibration.wheelbase_m *= c.wheelbase_factor;
    FusionConfig cfg = default_fusion_config();
    if (!c.imu) {
      cfg.imu.enabled = false;
      cfg.wheels.config[kRlVyaw] = true;
    }
    if (c.start_off) {
      cfg.initialize_from_ips = false;
      cfg.heading_hypotheses = 1;
      cfg.initial_state = {1.5 + 3.0, 1.2, 0, 0, 0, 0, 0, 0, 0, 0};
    }
    cfg.finalize();
    FusionRun run = run_fusion(sim.dataset, cfg);
    const AteResult ate = ate_of(sim.dataset.groundtruth, to_trajectory(run.filtered));
    FusedResult r{sim, run, ate};
    const double late = error_after(r, 20.0);
    const bool converged = late < 0.1;
    std::printf("%-14s: ATE %.1f mm, largest error after 20 s %.1f mm, %zu health failures, %ld resets, %ld of %zu "
                "outputs unhealthy%s\n",
                c.name, ate.translation_m.mean * 1e3, late * 1e3, run.health.events.size(), run.health.resets,
                run.health.unhealthy_outputs, run.filtered.size(),
                run.health.events.empty() ? "" : (std::string(", first: ") + to_string(run.health.events[0].issue) +
                                                  " at " + std::to_string(run.health.events[0].t) + " s")
                                                     .c_str());
    for (const auto& st : run.stats)
      if (st.accepted) std::printf("    %-10s accepted %ld gated %ld\n", st.name.c_str(), st.accepted, st.rejected_gate);
    EXPECT_TRUE(converged || !run.health.ok()) << c.name << ": " << late << " m off with a clean health report";
    // A row 0.5 m off is marked unhealthy, or its covariance says it may be that far off (within
    // 4 sigma: at the start 3 m off, with the 1 m prior std).
    for (std::size_t i = 0, k = 0; i < ate.t.size(); ++i) {
      while (k + 1 < run.filtered.size() && run.filtered[k].t < ate.t[i]) ++k;
      const FusedSample& f = run.filtered[k];
      const double std_m = std::sqrt(std::max(f.P(S::kX, S::kX), f.P(S::kY, S::kY)));
      if (ate.translation_errors_m[i] > 0.5 && f.healthy && ate.translation_errors_m[i] > 4 * std_m) {
        ADD_FAILURE() << c.name << ": " << ate.translation_errors_m[i] << " m off at " << ate.t[i] << " s, healthy, std "
                      << std_m << " m";
        break;
      }
    }
  }
}

// A corrupt wheel stream (a speed 20x the real one, with a tiny variance) and no IPS to catch it:
// the filter follows it past any physical speed, and the monitor says so at once.
TEST(Health, ASpeedBeyondThePhysicalLimitIsAFailure) {
  using namespace fusionmap::test;
  SimulationResult sim = simulate(builtin("paper_v030_w078"), 1);
  for (auto& w : sim.dataset.wheels) {
    w.left *= 20;
    w.right *= 20;
  }
  FusionConfig cfg = default_fusion_config();
  cfg.ips.enabled = false;
  cfg.imu.enabled = false;  // With the IMU the corrupt wheels are gated: nothing would diverge.
  cfg.initial_state = {1.5, 1.2, 0, 0, 0, 0, 0, 0, 0, 0};
  cfg.finalize();
  const FusionRun run = run_fusion(sim.dataset, cfg);
  ASSERT_FALSE(run.health.events.empty());
  EXPECT_EQ(run.health.events.front().issue, HealthIssue::kSpeed);
  EXPECT_EQ(run.health.resets, 0) << "nothing absolute to re-localise from";
  EXPECT_GT(run.health.unhealthy_outputs, 0);
  EXPECT_NE(format_diagnostics(run.filtered).find(",0,"), std::string::npos);
}

}  // namespace
}  // namespace fusionmap::fusion

namespace fusionmap::fusion {
namespace {

// The RTS smoother runs through a reset as through any correction (the predict records after it
// start from the reset state): across one, its output stays finite, and after it no worse than
// the filter's.
TEST(Health, TheSmootherRunsThroughAReset) {
  using namespace fusionmap::test;
  FusionConfig cfg = default_fusion_config();
  cfg.initialize_from_ips = false;
  cfg.initial_state = {1.5 + 0.5, 1.2 - 0.3, 0, 0, 0, 0, 0, 0, 0, 0};
  cfg.initial_estimate_covariance = {1e-4, 1e-4, 1e-3, 0.01, 0.01, 0.01, 0.1, 0.1, 1e-5, 1e-3};
  cfg.ips.max_consecutive_rejections = 0;  // Only the health monitor's reset ends the lock-out.
  RunOptions ro;
  ro.smooth = true;
  const FusedResult r = simulate_and_fuse(without_systematic_errors(builtin("paper_v030_w078")), 2, cfg, ro);
  ASSERT_EQ(r.run.health.resets, 1);
  const double t_reset = r.run.health.events.front().t;
  for (const FusedSample& s : r.run.smoothed) {
    ASSERT_TRUE(s.x.allFinite()) << s.t;
    ASSERT_TRUE(s.P.allFinite()) << s.t;
  }
  const AteResult smoothed = ate_of(r.sim.dataset.groundtruth, to_trajectory(r.run.smoothed));
  double filter_after = 0, smoother_after = 0;
  int n = 0;
  for (std::size_t i = 0; i < r.ate.t.size() && i < smoothed.t.size(); ++i) {
    if (r.ate.t[i] < t_reset + 5.0) continue;
    filter_after += r.ate.translation_errors_m[i];
    smoother_after += smoothed.translation_errors_m[i];
    ++n;
  }
  ASSERT_GT(n, 100);
  std::printf("reset at %.2f s; from 5 s after it: filter %.2f mm, smoother %.2f mm mean\n", t_reset,
              1e3 * filter_after / n, 1e3 * smoother_after / n);
  EXPECT_LE(smoother_after, filter_after);  // Measured: reset at 3.39 s; 3.06 mm filter, 1.76 mm smoother.
}

}  // namespace
}  // namespace fusionmap::fusion
