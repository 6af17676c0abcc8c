#include <gtest/gtest.h>

#include <cmath>

#include "core/angles.hpp"
#include "sim/motion_profile.hpp"
#include "sim/scenario.hpp"
#include "sim/trajectory.hpp"
#include "sim/sim_test_util.hpp"

namespace fusionmap {

TEST(SmoothMove, ReachesDistanceWithinLimits) {
  for (double d : {-3.0, -0.01, 0.05, 1.0, 10.0}) {
    const SmoothMove m(d, 0.3, 0.4);
    EXPECT_NEAR(m.position(m.duration()), d, 1e-12);
    double prev_v = 0.0;
    for (double t = 0; t <= m.duration(); t += 1e-3) {
      EXPECT_LE(std::abs(m.rate(t)), 0.3 + 1e-12);
      EXPECT_LE(std::abs(m.accel(t)), 0.4 + 1e-12);
      EXPECT_LT(std::abs(m.rate(t) - prev_v), 0.4 * 1e-3 + 1e-9) << "velocity jumps at t=" << t;
      prev_v = m.rate(t);
      // Rate is the derivative of position, accel of rate (central differences).
      const double h = 1e-6;
      if (t > h && t < m.duration() - h) {
        EXPECT_NEAR((m.position(t + h) - m.position(t - h)) / (2 * h), m.rate(t), 1e-6);
        EXPECT_NEAR((m.rate(t + h) - m.rate(t - h)) / (2 * h), m.accel(t), 1e-4);
      }
    }
    EXPECT_EQ(m.rate(m.duration()), 0.0);
  }
}

TEST(SmoothMove, ShortMoveLowersPeak) {
  const SmoothMove m(0.01, 0.3, 0.4);
  EXPECT_LT(std::abs(m.peak_rate()), 0.3);
  EXPECT_NEAR(m.peak_rate(), std::sqrt(2 * 0.4 * 0.01 / kPi), 1e-12);
}

namespace {
GroundTruth paper_fast() {
  const Scenario s = load_scenario(resolve_scenario("paper_v030_w078"));
  return GroundTruth(s.start, s.path, s.limits, s.duration_s);
}
}  // namespace

TEST(GroundTruth, IntegratedVelocitiesReproducePoses) {
  // Integrate the ground truth's own body velocities (v, w) at 100 Hz with the exact arc update;
  // the poses must agree with the ground-truth poses. Bound: 1 mm and 1e-4 rad after 60 s.
  const GroundTruth gt = paper_fast();
  const double dt = 0.01;
  KinematicState s0 = gt.at(0.0);
  double x = s0.x, y = s0.y, yaw = s0.yaw;
  double max_pos_err = 0.0, max_yaw_err = 0.0;
  for (int k = 1; k * dt <= gt.duration(); ++k) {
    // Simpson's rule for yaw and midpoint heading for position.
    const KinematicState a = gt.at((k - 1) * dt), m = gt.at((k - 0.5) * dt), b = gt.at(k * dt);
    const double dyaw = dt / 6.0 * (a.w + 4 * m.w + b.w);
    const double ds = dt / 6.0 * (a.v + 4 * m.v + b.v);
    x += ds * std::cos(yaw + 0.5 * dyaw);
    y += ds * std::sin(yaw + 0.5 * dyaw);
    yaw += dyaw;
    max_pos_err = std::max(max_pos_err, std::hypot(x - b.x, y - b.y));
    max_yaw_err = std::max(max_yaw_err, std::abs(wrap_angle(yaw - b.yaw)));
  }
  EXPECT_LT(max_pos_err, 1e-3);
  EXPECT_LT(max_yaw_err, 1e-4);
}

TEST(GroundTruth, DerivativesAreConsistent) {
  const GroundTruth gt = paper_fast();
  const double h = 1e-5;
  for (double t = 0.5; t < 59.5; t += 0.173) {
    const KinematicState a = gt.at(t - h), s = gt.at(t), b = gt.at(t + h);
    const double vx_world = (b.x - a.x) / (2 * h), vy_world = (b.y - a.y) / (2 * h);
    EXPECT_NEAR(vx_world, s.v * std::cos(s.yaw), 1e-5) << t;
    EXPECT_NEAR(vy_world, s.v * std::sin(s.yaw), 1e-5) << t;
    EXPECT_NEAR((b.yaw - a.yaw) / (2 * h), s.w, 1e-5) << t;
    EXPECT_NEAR((b.v - a.v) / (2 * h), s.a, 1e-3) << t;
    EXPECT_NEAR((b.w - a.w) / (2 * h), s.alpha, 1e-3) << t;
  }
}

TEST(GroundTruth, RespectsLimitsAndNeverJumps) {
  const Scenario sc = load_scenario(resolve_scenario("paper_v030_w078"));
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  KinematicState prev = gt.at(0);
  double v_peak = 0, w_peak = 0;
  for (double t = 1e-3; t <= gt.duration(); t += 1e-3) {
    const KinematicState s = gt.at(t);
    EXPECT_LE(s.v, sc.limits.v_max_mps + 1e-9);
    EXPECT_LE(std::abs(s.w), sc.limits.omega_max_radps + 1e-9);
    EXPECT_LE(std::abs(s.a), sc.limits.a_max_mps2 + 1e-9);
    EXPECT_LE(std::abs(s.alpha), sc.limits.alpha_max_radps2 + 1e-9);
    EXPECT_LE(std::hypot(s.x - prev.x, s.y - prev.y), sc.limits.v_max_mps * 1e-3 + 1e-9);
    v_peak = std::max(v_peak, s.v);
    w_peak = std::max(w_peak, std::abs(s.w));
    prev = s;
  }
  // The paper's speed setting is actually reached.
  EXPECT_NEAR(v_peak, 0.3, 1e-6);
  EXPECT_NEAR(w_peak, 0.78, 1e-6);
}

TEST(GroundTruth, ClosedPathReturnsToStart) {
  using namespace fusionmap::test;
  const std::vector<PathSegment> loop{straight(2.0), arc(kPi / 2), straight(1.0), arc(kPi / 2),
                                      straight(2.0), arc(kPi / 2), straight(1.0), arc(kPi / 2), wait(100)};
  const GroundTruth gt(Eigen::Vector3d(1, 1, 0), loop, MotionLimits{}, 200.0);
  const KinematicState end = gt.at(199.0);
  EXPECT_NEAR(end.x, 1.0, 1e-6);
  EXPECT_NEAR(end.y, 1.0, 1e-6);
  EXPECT_NEAR(wrap_angle(end.yaw), 0.0, 1e-9);
  EXPECT_EQ(end.v, 0.0);
}

TEST(GroundTruth, PiecesEndAtRestWhereTheSegmentDurationsSay) {
  using namespace fusionmap::test;
  // The mapping lap with a seeded start heading: a rest and a turn, then the lap's ten moves.
  Scenario sc = load_scenario(resolve_scenario("mapping"));
  const double end = scenario_path_end(sc, 3);
  sc.duration_s = end - 1e-6;
  const GroundTruth gt = scenario_ground_truth(sc, 3);
  const std::vector<double> ends = gt.piece_end_times();
  ASSERT_EQ(ends.size(), sc.path.size() + 2);  // The start heading offset of seed 3 is not zero.
  EXPECT_NEAR(ends.back(), end, 1e-9);
  double t = ends[1];
  for (std::size_t i = 0; i < sc.path.size(); ++i) {
    t += segment_duration(sc.path[i], sc.limits);
    EXPECT_NEAR(ends[i + 2], t, 1e-9) << i;
  }
  for (double te : ends) {
    const KinematicState s = gt.at(te);
    EXPECT_NEAR(s.v, 0.0, 1e-9) << te;
    EXPECT_NEAR(s.w, 0.0, 1e-9) << te;
  }
  // Inside a move the robot is moving; a 1.5 m move at 0.3 m/s takes 5 s plus its ramps.
  EXPECT_GT(std::abs(gt.at(0.5 * (ends[2] + ends[3])).v), 0.2);
  EXPECT_NEAR(segment_duration(straight(1.5), sc.limits), 1.5 / 0.3 + kPi * 0.3 / (2 * 0.4), 1e-9);
  EXPECT_EQ(segment_duration(wait(2.5), sc.limits), 2.5);
}

TEST(GroundTruth, StationaryStaysPut) {
  const Scenario sc = load_scenario(resolve_scenario("stationary"));
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  for (double t = 0; t <= 60; t += 0.5) {
    const KinematicState s = gt.at(t);
    EXPECT_EQ(s.x, sc.start.x());
    EXPECT_EQ(s.y, sc.start.y());
    EXPECT_EQ(s.v, 0.0);
  }
}

}  // namespace fusionmap
