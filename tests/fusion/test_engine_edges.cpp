// The engine's edge cases: the history boundary, re-sent copies, late arrivals beyond the
// window, stamps that are not finite or jump far ahead, and a restart.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "core/rng.hpp"
#include "engine_test_util.hpp"
#include "fusion/engine.hpp"
#include "fusion/preprocess.hpp"

namespace fusionmap::fusion {

namespace {
using Engine = FusionEngine<PlanarMotionModel>;
using test::engine_options;
using test::paper_measurements;
constexpr double kInf = std::numeric_limits<double>::infinity();

void init(Engine& e, double t0) {
  FusionConfig cfg = default_fusion_config();
  cfg.finalize();
  Vec<PlanarState::kDim> x0 = Vec<PlanarState::kDim>::Zero();
  x0[0] = 1.5;
  x0[1] = 1.2;
  Mat<PlanarState::kDim> P0 = Mat<PlanarState::kDim>::Zero(), Q = Mat<PlanarState::kDim>::Zero();
  for (int i = 0; i < PlanarState::kDim; ++i) {
    P0(i, i) = cfg.initial_estimate_covariance[i];
    Q(i, i) = cfg.process_noise_covariance[i];
  }
  e.initialize(x0, P0, Q, t0);
}

long total(const Engine& e, long SensorStats::*field) {
  long n = 0;
  for (const SensorStats& s : e.stats()) n += s.*field;
  return n;
}

/// Index in `ms` of the measurement the engine pruned last (the one just before its history).
std::size_t last_pruned(const Engine& e, const std::vector<Measurement>& ms) {
  const Measurement& front = e.history().front().m;
  const auto it = std::find_if(ms.begin(), ms.end(), [&](const Measurement& m) {
    return m.t == front.t && m.sensor == front.sensor && m.channel == front.channel && m.seq == front.seq;
  });
  return static_cast<std::size_t>(it - ms.begin()) - 1;
}
}  // namespace

// A re-sent copy of the measurement pruned last carries the stamp of the base state, the oldest
// time kept. It is too old (it is already folded into that state), not applied a second time.
TEST(EngineEdges, ResentCopyOfTheLastPrunedMeasurementIsTooOld) {
  const std::vector<Measurement> ms = paper_measurements(4);
  Engine e(engine_options(0.5));
  init(e, ms.front().t);
  std::size_t i = 0;
  for (; ms[i].t < 10.0; ++i) e.push(ms[i]);
  const Vec<PlanarState::kDim> x = e.ekf().x();
  const Measurement copy = ms[last_pruned(e, ms)];
  const CorrectResult r = e.push(copy);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason, Rejection::kTooOld);
  EXPECT_EQ(e.stats()[copy.sensor].too_old, 1);
  EXPECT_EQ(total(e, &SensorStats::replays), 0);
  EXPECT_EQ(e.ekf().x(), x);
}

// A copy whose sequence number sorts it before the original (same stream, same stamp) lands in
// front of it: the duplicate scan looks forwards within the stamp as well as backwards.
TEST(EngineEdges, DuplicateScanLooksBothWaysWithinTheStamp) {
  const std::vector<Measurement> ms = paper_measurements(4);
  Engine e(engine_options(0.5));
  init(e, ms.front().t);
  std::size_t i = 0;
  for (; ms[i].t < 10.0; ++i) e.push(ms[i]);
  const Vec<PlanarState::kDim> x = e.ekf().x();
  Measurement copy = ms[i - 5];
  ASSERT_GT(copy.seq, 0u);
  copy.seq -= 1;
  const CorrectResult r = e.push(copy);
  EXPECT_EQ(r.reason, Rejection::kDuplicate);
  EXPECT_EQ(e.stats()[copy.sensor].duplicate, 1);
  EXPECT_EQ(e.ekf().x(), x);
}

// Arrival with delays inside the window, some beyond it, and re-sent copies: the estimate equals
// sorted arrival of the measurements that were not too old, to the bit, and every refusal is
// counted under its reason.
TEST(EngineEdges, LateBeyondTheWindowAndResentCopiesAreRefusedAndCounted) {
  const std::vector<Measurement> sorted = paper_measurements(3);
  std::vector<Measurement> arrivals, kept;
  Rng r(29);
  long beyond = 0, resent = 0;
  for (const Measurement& m : sorted) {
    Measurement a = m;
    if (r.bernoulli(0.01) && m.t > sorted.front().t + 5.0 && m.t < sorted.back().t - 5.0) {
      a.t_arrival = m.t + r.uniform(2.0, 3.0);  // History is 1 s: certainly too old.
      ++beyond;
    } else {
      a.t_arrival = m.t + r.uniform(0.0, 0.5);
      kept.push_back(m);
      if (r.bernoulli(0.01)) {
        Measurement copy = a;
        copy.t_arrival += r.uniform(0.0, 0.4);  // Inside the window: a duplicate.
        arrivals.push_back(copy);
        ++resent;
      }
    }
    arrivals.push_back(a);
  }
  std::stable_sort(arrivals.begin(), arrivals.end(),
                   [](const Measurement& x, const Measurement& y) { return x.t_arrival < y.t_arrival; });
  Engine a(engine_options()), b(engine_options());
  init(a, sorted.front().t);
  init(b, sorted.front().t);
  for (const Measurement& m : kept) a.push(m);
  for (const Measurement& m : arrivals) b.push(m);
  std::printf("%ld beyond the window, %ld re-sent: too_old %ld, duplicate %ld, replays %ld\n", beyond, resent,
              total(b, &SensorStats::too_old), total(b, &SensorStats::duplicate), total(b, &SensorStats::replays));
  ASSERT_GT(beyond, 100);
  ASSERT_GT(resent, 100);
  EXPECT_EQ(total(b, &SensorStats::too_old), beyond);
  EXPECT_EQ(total(b, &SensorStats::duplicate), resent);
  EXPECT_EQ(a.ekf().x(), b.ekf().x());
  EXPECT_EQ(a.ekf().P(), b.ekf().P());
  EXPECT_EQ(total(a, &SensorStats::accepted), total(b, &SensorStats::accepted));
}

TEST(EngineEdges, NonFiniteStampIsRefused) {
  const std::vector<Measurement> ms = paper_measurements(5);
  Engine e(engine_options());
  init(e, ms.front().t);
  for (std::size_t i = 0; i < 100; ++i) e.push(ms[i]);
  const double t = e.time();
  for (double bad : {std::nan(""), kInf, -kInf}) {
    Measurement m = ms[100];
    m.t = bad;
    EXPECT_EQ(e.push(m).reason, Rejection::kNotFinite);
  }
  EXPECT_EQ(total(e, &SensorStats::bad_stamp), 3);
  EXPECT_EQ(e.time(), t);
  EXPECT_TRUE(e.ekf().x().allFinite());
}

// One stamp 1e6 s ahead is refused and the filter carries on; a run of them means the data
// really jumped, and after kTimeJumpConfirmations refusals the next one is taken.
TEST(EngineEdges, TimeJumpRefusedUnlessConfirmed) {
  const std::vector<Measurement> ms = paper_measurements(5);
  EngineOptions o = engine_options();
  o.max_time_jump_s = 10.0;
  Engine e(o);
  init(e, ms.front().t);
  for (std::size_t i = 0; i < 100; ++i) e.push(ms[i]);
  Measurement far = ms[100];
  far.t += 1e6;
  EXPECT_EQ(e.push(far).reason, Rejection::kTimeJump);
  for (std::size_t i = 100; i < 200; ++i) e.push(ms[i]);
  EXPECT_NEAR(e.time(), ms[199].t, 1e-12) << "one bad stamp must not carry the filter away";
  for (int k = 0; k < Engine::kTimeJumpConfirmations; ++k) {
    Measurement m = ms[200 + k];
    m.t += 1e6;
    EXPECT_EQ(e.push(m).reason, Rejection::kTimeJump);
  }
  Measurement m = ms[200 + Engine::kTimeJumpConfirmations];
  m.t += 1e6;
  e.push(m);
  EXPECT_EQ(e.time(), m.t);
  EXPECT_EQ(total(e, &SensorStats::time_jump), 1 + Engine::kTimeJumpConfirmations);
  EXPECT_TRUE(e.ekf().x().allFinite());
  EXPECT_TRUE(e.ekf().P().allFinite());
}

TEST(EngineEdges, InitializeStartsTheCountersAndDecisionsAfresh) {
  const std::vector<Measurement> ms = paper_measurements(6);
  EngineOptions o = engine_options();
  o.record_decisions = true;
  Engine e(o);
  init(e, ms.front().t);
  for (std::size_t i = 0; i < 500; ++i) e.push(ms[i]);
  e.push(ms[10]);  // Too old by now.
  ASSERT_GT(total(e, &SensorStats::accepted), 0);
  init(e, ms[500].t);
  for (const SensorStats& s : e.stats()) {
    EXPECT_EQ(s.accepted + s.rejected_gate + s.rejected_other + s.too_old + s.duplicate + s.replays, 0) << s.name;
    EXPECT_EQ(s.nis_count, 0) << s.name;
  }
  EXPECT_EQ(e.stats()[kSensorIps].name, "ips");
  for (const auto& d : e.decisions()) EXPECT_TRUE(d.empty());
  EXPECT_TRUE(e.history().empty());
}

}  // namespace fusionmap::fusion

namespace fusionmap::fusion {
namespace {

// Differential VO across a loss that moved the keyframe: the later pose carries the dead-reckoned
// error of the restart (here 0.2 m), so the step across it must not become a twist. With the
// chain start known the step is skipped and counted; without it, a 2.3 m/s twist comes out.
TEST(Preprocess, DifferentialVoSkipsTheStepAcrossAMovedKeyframe) {
  Dataset d;
  for (int k = 0; k <= 10; ++k) {
    StampedPose p;
    p.t = 0.1 * k;
    p.p = {0.03 * k + (k >= 6 ? 0.2 : 0.0), 0.0, 0.0};
    d.visual_odometry.push_back(p);
  }
  FusionConfig cfg = default_fusion_config();
  cfg.ips.enabled = cfg.wheels.enabled = cfg.imu.enabled = false;
  cfg.visual_odometry.enabled = true;
  cfg.finalize();
  auto fastest = [](const std::vector<Measurement>& ms) {
    double v = 0.0;
    for (const Measurement& m : ms) v = std::max(v, m.z[0]);
    return v;
  };
  PreprocessReport plain;
  const std::vector<Measurement> unbroken = make_measurements(d, cfg, plain);
  EXPECT_EQ(unbroken.size(), 10u);
  EXPECT_NEAR(fastest(unbroken), 2.3, 1e-9);
  EXPECT_EQ(plain.vo_chain_breaks, 0);

  d.visual_odometry_chain_starts = {0.6};
  PreprocessReport rep;
  const std::vector<Measurement> broken = make_measurements(d, cfg, rep);
  EXPECT_EQ(broken.size(), 9u);
  EXPECT_NEAR(fastest(broken), 0.3, 1e-9);
  EXPECT_EQ(rep.vo_chain_breaks, 1);
}

}  // namespace
}  // namespace fusionmap::fusion
