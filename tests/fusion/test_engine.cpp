#include <gtest/gtest.h>

#include <algorithm>

#include "core/rng.hpp"
#include "engine_test_util.hpp"
#include "fusion/engine.hpp"
#include "fusion/preprocess.hpp"

namespace fusionmap::fusion {

namespace {
using Engine = FusionEngine<PlanarMotionModel>;
using test::engine_options;
using test::paper_measurements;

void init(Engine& e, const std::vector<Measurement>& ms) {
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
  e.initialize(x0, P0, Q, ms.front().t);
}
}  // namespace

// Shuffling the arrival order inside the history window gives the same estimate as sorted
// arrival, to 1e-9 (in fact bit for bit: the processing order is the same).
TEST(Engine, ShuffledArrivalEqualsSortedArrival) {
  const std::vector<Measurement> sorted = paper_measurements(3);
  std::vector<Measurement> shuffled = sorted;
  Rng r(17);
  // Delay each measurement by a random amount below the history length, then deliver by arrival.
  for (auto& m : shuffled) m.t_arrival = m.t + r.uniform(0.0, 0.5);
  std::stable_sort(shuffled.begin(), shuffled.end(),
                   [](const Measurement& a, const Measurement& b) { return a.t_arrival < b.t_arrival; });
  ASSERT_FALSE(std::is_sorted(shuffled.begin(), shuffled.end(), process_before));

  EngineOptions o = engine_options();
  o.record_decisions = true;
  Engine a(o), b(o);
  init(a, sorted);
  init(b, sorted);
  for (const auto& m : sorted) a.push(m);
  for (const auto& m : shuffled) b.push(m);
  EXPECT_LT((a.ekf().x() - b.ekf().x()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((a.ekf().P() - b.ekf().P()).cwiseAbs().maxCoeff(), 1e-9);
  // Every posterior still in the history agrees too, and the counts are the same.
  ASSERT_EQ(a.history().size(), b.history().size());
  for (std::size_t i = 0; i < a.history().size(); ++i) {
    EXPECT_LT((a.history()[i].x - b.history()[i].x).cwiseAbs().maxCoeff(), 1e-9);
  }
  for (int s = 0; s < kSensorCount; ++s) {
    EXPECT_EQ(a.stats()[s].accepted, b.stats()[s].accepted);
    EXPECT_EQ(a.stats()[s].rejected_gate, b.stats()[s].rejected_gate);
    // The NIS summary survives the rollbacks: it is the mean over the final decisions of the
    // accepted measurements, in both orders.
    if (b.stats()[s].accepted == 0) continue;  // No such sensor in the stream (visual odometry).
    double nis = 0;
    long dof = 0;
    for (const CorrectResult& d : b.decisions()[s]) {
      if (!d.accepted) continue;
      nis += d.nis;
      dof += d.dim;
    }
    ASSERT_GT(dof, 0) << s;
    EXPECT_EQ(b.stats()[s].nis_dof, dof) << s;
    EXPECT_NEAR(b.stats()[s].nis_sum / dof, nis / dof, 1e-9 * (1 + nis / dof)) << s;
    EXPECT_NEAR(a.stats()[s].nis_sum / dof, nis / dof, 1e-9 * (1 + nis / dof)) << s;
  }
  long replays = 0;
  for (const auto& s : b.stats()) replays += s.replays;
  EXPECT_GT(replays, 1000);
}

TEST(Engine, TooOldAndDuplicateMeasurementsAreCountedNotApplied) {
  const std::vector<Measurement> ms = paper_measurements(4);
  Engine e(engine_options(0.5));
  init(e, ms);
  std::size_t i = 0;
  for (; ms[i].t < 10.0; ++i) e.push(ms[i]);
  const Vec<PlanarState::kDim> x = e.ekf().x();
  // A measurement from 2 s ago: beyond the 0.5 s history.
  Measurement old = ms[i / 2];
  old.seq += 1000000;
  e.push(old);
  EXPECT_EQ(e.stats()[old.sensor].too_old, 1);
  EXPECT_EQ(e.ekf().x(), x);
  // The same stamp again from the same sensor.
  const Measurement dup = ms[i - 1];
  e.push(dup);
  EXPECT_EQ(e.stats()[dup.sensor].duplicate, 1);
  EXPECT_EQ(e.ekf().x(), x);
}

TEST(Engine, NanMeasurementIsRejectedAndFilterStaysFinite) {
  const std::vector<Measurement> ms = paper_measurements(5);
  Engine e(engine_options());
  init(e, ms);
  for (std::size_t i = 0; i < 2000; ++i) {
    Measurement m = ms[i];
    if (i % 100 == 50) m.z[0] = std::nan("");
    e.push(m);
  }
  long other = 0;
  for (const auto& s : e.stats()) other += s.rejected_other;
  EXPECT_EQ(other, 20);
  EXPECT_TRUE(e.ekf().x().allFinite());
}

TEST(Engine, EstimateAtDoesNotChangeTheFilter) {
  const std::vector<Measurement> ms = paper_measurements(6);
  Engine e(engine_options());
  init(e, ms);
  for (std::size_t i = 0; i < 500; ++i) e.push(ms[i]);
  const Vec<PlanarState::kDim> x = e.ekf().x();
  Vec<PlanarState::kDim> xa;
  Mat<PlanarState::kDim> Pa;
  e.estimate_at(e.time() + 0.3, xa, Pa);
  EXPECT_EQ(e.ekf().x(), x);
  EXPECT_GT(Pa(0, 0), e.ekf().P()(0, 0));
}

}  // namespace fusionmap::fusion
