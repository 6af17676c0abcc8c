// The pose graph: a loop closure takes the drift out of a square driven with drifting odometry,
// and a wrong loop planted among right ones is rejected and counted.
#include <gtest/gtest.h>

#include <cmath>

#include "core/angles.hpp"
#include "core/rng.hpp"
#include "mapping/pose_graph.hpp"

namespace fusionmap::mapping {
namespace {

struct Square {
  std::vector<Pose2> truth, odometry;
  std::vector<Link> links;
};

/// One lap of a 4 m square, a node every 0.25 m; the odometry under-reads yaw by
/// 2 % and adds noise, so it drifts; odometry links carry a 1 cm / 0.5 deg std.
Square square() {
  Square s;
  Rng rng(3, "graph");
  Pose2 p;
  for (int side = 0; side < 4; ++side) {
    for (int k = 0; k < 16; ++k) {
      s.truth.push_back(p);
      p = compose(p, {0.25, 0.0, k == 15 ? M_PI / 2 : 0.0});
    }
  }
  s.truth.push_back(p);
  s.odometry.push_back(s.truth[0]);
  Eigen::Matrix3d info = Eigen::Vector3d(1e4, 1e4, 1.0 / std::pow(0.5 * M_PI / 180, 2)).asDiagonal();
  for (std::size_t i = 1; i < s.truth.size(); ++i) {
    Pose2 d = between(s.truth[i - 1], s.truth[i]);
    d.yaw *= 0.98;
    d.x += rng.normal(0, 0.01);
    d.y += rng.normal(0, 0.01);
    d.yaw += rng.normal(0, 0.5 * M_PI / 180);
    s.odometry.push_back(compose(s.odometry.back(), d));
    s.links.push_back({static_cast<int>(i - 1), static_cast<int>(i), LinkType::kOdometry, d, info});
  }
  return s;
}

double rms_error(const std::vector<Pose2>& a, const std::vector<Pose2>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += std::pow(a[i].x - b[i].x, 2) + std::pow(a[i].y - b[i].y, 2);
  return std::sqrt(s / a.size());
}

Link loop(const Square& s, int from, int to, const Pose2& measured) {
  const Eigen::Matrix3d info = Eigen::Vector3d(1.0 / 0.0004, 1.0 / 0.0004, 1.0 / std::pow(1.0 * M_PI / 180, 2)).asDiagonal();
  (void)s;
  return {from, to, LinkType::kLoop, measured, info};
}

TEST(PoseGraph, ALoopClosureTakesOutTheDriftAndAWrongOneIsRejected) {
  Square s = square();
  const int last = static_cast<int>(s.truth.size()) - 1;
  const double before = rms_error(s.truth, s.odometry);
  // The robot is back at the start: the last node sees the first one.
  s.links.push_back(loop(s, 0, last, between(s.truth[0], s.truth[last])));
  const GraphResult good = optimize_graph(s.odometry, s.links, GraphOptions{});
  const double after = rms_error(s.truth, good.poses);
  std::printf("square: odometry RMS error %.1f mm, optimised %.1f mm (%d iterations)\n", 1e3 * before, 1e3 * after,
              good.iterations);
  EXPECT_TRUE(good.converged);
  EXPECT_EQ(good.rejected_links, 0);
  EXPECT_LT(after, 0.4 * before);  // Measured 159.5 -> 53.7 mm: one loop spreads the drift over the lap.
  // A wrong loop: node 20 (on the second side) claimed to be where node 52 (fourth side) is.
  s.links.push_back(loop(s, 20, 52, {0.0, 0.0, 0.0}));
  const GraphResult bad = optimize_graph(s.odometry, s.links, GraphOptions{});
  EXPECT_EQ(bad.rejected_links, 1);
  ASSERT_EQ(bad.rejected.size(), 1u);
  EXPECT_EQ(bad.rejected[0], static_cast<int>(s.links.size()) - 1);
  EXPECT_NEAR(rms_error(s.truth, bad.poses), after, 1e-6);
}

TEST(PoseGraph, BetweenAndComposeAreInverse) {
  const Pose2 a{1.0, -2.0, 2.5}, b{-0.5, 0.7, -2.9};
  const Pose2 d = between(a, b), back = compose(a, d);
  EXPECT_NEAR(back.x, b.x, 1e-12);
  EXPECT_NEAR(back.y, b.y, 1e-12);
  EXPECT_NEAR(wrap_angle(back.yaw - b.yaw), 0.0, 1e-12);
}

}  // namespace
}  // namespace fusionmap::mapping
