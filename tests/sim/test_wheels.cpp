#include <gtest/gtest.h>

#include <cmath>

#include "core/angles.hpp"
#include "fusion/wheel_odometry.hpp"
#include "sim/sim_test_util.hpp"
#include "sim/wheel_sim.hpp"
#include "core/error.hpp"
#include "io/dataset.hpp"
#include "test_util.hpp"

#include <sstream>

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

namespace fusionmap {

using namespace fusionmap::test;

// Stamps arrive 1-6 ms after the sampling instant (the 50 Hz grid here, no sample jitter).
TEST(WheelSim, StampsArriveLateByTheHostDelay) {
  Scenario sc = quiet_scenario(10.0, {straight(1.0), wait(1e4)});
  sc.wheels.stamp_delay_min_s = 0.001;
  sc.wheels.stamp_delay_max_s = 0.006;
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  Rng rng(4, "wheels");
  const auto ticks = simulate_wheels(sc.wheels, sc.robot, gt, rng);
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    const double delay = ticks[i].t - static_cast<double>(i) / sc.wheels.rate_hz;
    EXPECT_GE(delay, 0.001 - 1e-9) << i;
    EXPECT_LE(delay, 0.006 + 1e-9) << i;
    if (i > 0) {
      EXPECT_GT(ticks[i].t, ticks[i - 1].t);
    }
  }
}

// 16-bit counters wrap: wheels.csv holds values in [0, 65535], and reading it back unwraps them
// into the cumulative counts, across several wraps (7 m is about 82,000 ticks).
TEST(WheelSim, SixteenBitCountersWrapAndTheReaderUnwrapsThem) {
  Scenario sc = quiet_scenario(40.0, {straight(7.0), wait(1e4)});
  sc.wheels.counter_bits = 16;
  SimulationResult r = simulate(sc, 3);
  ASSERT_EQ(r.dataset.calibration.encoder_counter_bits, 16);
  const std::string csv = format_wheels(r.dataset.wheels, 16);
  test::TempDir d;
  test::write_file(d.file("wheels.csv"), csv);
  int wraps = 0;
  long long prev = -1, biggest = 0;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // Header.
  while (std::getline(in, line)) {
    const long long left = std::stoll(line.substr(line.find(',') + 1));
    biggest = std::max(biggest, left);
    if (prev >= 0 && left < prev - 30000) ++wraps;
    prev = left;
  }
  std::printf("raw left counter: %d wraps, largest value %lld\n", wraps, biggest);
  EXPECT_GE(wraps, 1);
  EXPECT_LE(biggest, 65535);
  const std::vector<WheelTicks> back = read_wheels(d.file("wheels.csv"), 16);
  ASSERT_EQ(back.size(), r.dataset.wheels.size());
  const int64_t offset = back.front().left - r.dataset.wheels.front().left;  // The counter's start.
  for (std::size_t i = 0; i < back.size(); ++i) {
    ASSERT_EQ(back[i].left - offset, r.dataset.wheels[i].left) << i;
  }
  // Values outside the counter's range are an error naming the line.
  test::write_file(d.file("bad.csv"), "t_s,left_ticks,right_ticks\n0.0,65536,0\n");
  EXPECT_NE(test::error_of<ParseError>([&] { read_wheels(d.file("bad.csv"), 16); }).find("16-bit encoder counter"),
            std::string::npos);
}

}  // namespace fusionmap
