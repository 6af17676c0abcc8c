#include <gtest/gtest.h>

#include <cmath>

#include "core/angles.hpp"
#include "fusion/wheel_odometry.hpp"
#include "sim/sim_test_util.hpp"
#include "sim/wheel_sim.hpp"

namespace fusionmap {

using namespace fusionmap::test;

namespace {
struct DrResult {
  double yaw_true, yaw_dr, dist_true, dist_dr;
};
DrResult dead_reckon(const Scenario& sc) {
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  Rng rng(4, "wheels");
  const auto ticks = simulate_wheels(sc.wheels, sc.robot, gt, rng);
  const Trajectory dr = fusion::wheel_dead_reckoning(ticks, sc.robot, sc.start);
  const KinematicState end = gt.at(dr.back().t);
  // Unwrapped dead-reckoned heading: sum the per-step changes.
  double yaw = sc.start.z();
  for (std::size_t i = 1; i < dr.size(); ++i) {
    yaw += wrap_angle(yaw_from_quat(dr[i].q) - yaw_from_quat(dr[i - 1].q));
  }
  return {end.yaw, yaw, std::hypot(end.x - sc.start.x(), end.y - sc.start.y()),
          (dr.back().p.head<2>() - sc.start.head<2>()).norm()};
}
}  // namespace

TEST(WheelSim, TicksAreQuantisedCumulativeCounts) {
  Scenario sc = quiet_scenario(20.0, {straight(2.0), wait(1e4)});
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  Rng rng(1, "wheels");
  const auto ticks = simulate_wheels(sc.wheels, sc.robot, gt, rng);
  EXPECT_NEAR(ticks.size(), 20.0 * sc.wheels.rate_hz + 1, 1.0);
  for (std::size_t i = 1; i < ticks.size(); ++i) {
    EXPECT_GE(ticks[i].left, ticks[i - 1].left);
    EXPECT_GT(ticks[i].t, ticks[i - 1].t);
  }
  // 2 m on the true (scaled) left wheel radius, to within one tick.
  const double expected = 2.0 / (sc.robot.wheel_radius_m * sc.wheels.left_radius_scale) * sc.robot.ticks_per_rev / (2 * kPi);
  EXPECT_NEAR(static_cast<double>(ticks.back().left), expected, 1.0);
}

// Unequal wheels (right smaller) make encoder-only dead reckoning turn left on a straight run,
// by dtheta = d (r/r_R - r/r_L) / b.
TEST(WheelSim, UnequalDiametersDriftAsPredicted) {
  Scenario sc = quiet_scenario(25.0, {straight(4.0), wait(1e4)});
  sc.wheels.wheelbase_scale = 1.0;
  const DrResult r = dead_reckon(sc);
  const double predicted = 4.0 * (1.0 / sc.wheels.right_radius_scale - 1.0 / sc.wheels.left_radius_scale) /
                           sc.robot.wheelbase_m;
  EXPECT_NEAR(r.yaw_true, 0.0, 1e-12);
  EXPECT_GT(r.yaw_dr, 0.0);  // Left, as predicted.
  EXPECT_NEAR(r.yaw_dr / predicted, 1.0, 0.03) << "dead-reckoned " << r.yaw_dr << " predicted " << predicted;
  // Swapping the error flips the direction.
  std::swap(sc.wheels.left_radius_scale, sc.wheels.right_radius_scale);
  EXPECT_LT(dead_reckon(sc).yaw_dr, 0.0);
}

// A wheelbase wider than the nominal one makes every turn look larger by the same ratio.
TEST(WheelSim, WrongWheelbaseScalesTurns) {
  Scenario sc = quiet_scenario(60.0, {turn(4 * kPi), wait(1e4)});
  sc.wheels.left_radius_scale = sc.wheels.right_radius_scale = 1.0;
  sc.wheels.wheelbase_scale = 1.03;
  const DrResult r = dead_reckon(sc);
  EXPECT_NEAR(r.yaw_true, 4 * kPi, 1e-9);
  EXPECT_NEAR(r.yaw_dr / r.yaw_true, 1.03, 0.002);
}

TEST(WheelSim, SlipInTurnsOverstatesRotation) {
  Scenario sc = quiet_scenario(60.0, {turn(4 * kPi), wait(1e4)});
  sc.wheels.left_radius_scale = sc.wheels.right_radius_scale = sc.wheels.wheelbase_scale = 1.0;
  const double base = dead_reckon(sc).yaw_dr;
  sc.wheels.slip_per_radps = 0.05;
  const double slipped = dead_reckon(sc).yaw_dr;
  EXPECT_GT(slipped, base * 1.01);  // 0.05 per rad/s at up to 0.78 rad/s.
  EXPECT_LT(slipped, base * 1.05);
}

}  // namespace fusionmap
