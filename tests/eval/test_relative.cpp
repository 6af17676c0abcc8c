#include <gtest/gtest.h>

#include <cmath>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "eval/rpe.hpp"
#include "eval/stationary.hpp"
#include "io/trajectory_io.hpp"
#include "test_util.hpp"

namespace fusionmap {

using test::error_of;

namespace {
/// Straight along x at 0.1 m per frame, 10 Hz.
Trajectory straight(int n, double step = 0.1) {
  Trajectory t;
  for (int i = 0; i < n; ++i) t.push_back({0.1 * i, {step * i, 0, 0}, Eigen::Quaterniond::Identity()});
  return t;
}
}  // namespace

TEST(Rpe, ScaleErrorPerFrame) {
  const Trajectory gt = straight(101);
  const Trajectory est = straight(101, 0.11);  // 10 % too long: 0.01 m per frame.
  RpeOptions o;
  const RpeResult r = compute_rpe(gt, est, o);
  EXPECT_EQ(r.pairs, 100u);
  EXPECT_NEAR(r.translation_m.mean, 0.01, 1e-12);
  EXPECT_NEAR(r.translation_m.std, 0.0, 1e-12);
  EXPECT_NEAR(r.rotation_deg.max, 0.0, 1e-9);
  // Delta in metres of ground-truth travel: 1 m = 10 frames, error 0.1 m; 10 disjoint pairs.
  o.delta = 1.0;
  o.unit = DeltaUnit::kMetres;
  const RpeResult m = compute_rpe(gt, est, o);
  EXPECT_EQ(m.pairs, 10u);
  EXPECT_NEAR(m.translation_m.mean, 0.1, 1e-9);
  // All pairs: every start i with a partner 1 m on.
  o.all_pairs = true;
  EXPECT_EQ(compute_rpe(gt, est, o).pairs, 91u);
  // Seconds: 0.5 s = 5 frames.
  o = RpeOptions{0.5, DeltaUnit::kSeconds, false};
  EXPECT_NEAR(compute_rpe(gt, est, o).translation_m.mean, 0.05, 1e-9);
}

TEST(Rpe, RotationDriftPerFrame) {
  const Trajectory gt = straight(50);
  Trajectory est = gt;
  for (std::size_t i = 0; i < est.size(); ++i) est[i].q = quat_from_yaw(0.01 * static_cast<double>(i));
  const RpeResult r = compute_rpe(gt, est, RpeOptions{});
  EXPECT_NEAR(r.rotation_deg.mean, 0.01 * 180 / kPi, 1e-9);
  EXPECT_THROW(compute_rpe(gt, est, RpeOptions{1000, DeltaUnit::kFrames, false}), Error);
}

TEST(SegmentErrors, ScaleErrorIsAPercentage) {
  const Trajectory gt = straight(201);  // 20 m.
  const Trajectory est = straight(201, 0.11);
  const auto segs = compute_segment_errors(gt, est);
  ASSERT_EQ(segs.size(), 5u);
  for (const auto& s : segs) {
    EXPECT_NEAR(s.translation_percent.mean, 10.0, 1e-6) << s.length_m;
    EXPECT_NEAR(s.translation_m.mean, 0.1 * s.length_m, 1e-6);
  }
  EXPECT_NEAR(segs[0].length_m, 2.0, 1e-9);
  EXPECT_NEAR(segs[4].length_m, 10.0, 1e-9);
  // A rigid offset of the whole estimate does not count: each segment is aligned at its start.
  Trajectory shifted = gt;
  for (auto& p : shifted) p.p += Eigen::Vector3d(5, -3, 1);
  EXPECT_LT(compute_segment_errors(gt, shifted, {3.0})[0].translation_m.max, 1e-9);
}

TEST(Stationary, DriftJumpStdAndPeakToPeak) {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> e, p;
  for (int i = 0; i <= 600; ++i) {
    t.push_back(0.1 * i);
    const double ey = (i % 2 == 0) ? 0.001 : -0.001;
    e.emplace_back(0.001 * 0.1 * i, ey, 0.0);  // 1 mm/s drift in x, +-1 mm in y.
    p.emplace_back(3.0 + e.back().x(), 2.0 + ey + (i == 300 ? 0.05 : 0.0), 0.0);
  }
  const StationaryStats s = analyse_stationary(t, e, p);
  EXPECT_NEAR(s.drift_mps.x(), 0.001, 1e-9);
  EXPECT_NEAR(s.drift_mps.y(), 0.0, 1e-6);
  EXPECT_NEAR(s.peak_to_peak_m.y(), 0.002, 1e-12);
  EXPECT_NEAR(s.std_m.y(), 0.001, 1e-5);
  EXPECT_NEAR(s.max_jump_m, std::hypot(0.0001, 0.052), 1e-9);
  EXPECT_NEAR(s.max_jump_t, 30.0, 1e-9);
  EXPECT_NEAR(s.duration_s, 60.0, 1e-9);
}

TEST(Association, GreedyIsOneToOne) {
  // evo iterates the shorter trajectory and takes each pose's nearest partner, so two estimate
  // stamps can share one ground-truth pose; TUM's greedy matching uses each stamp once.
  const Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // The default one is uninitialised.
  const Trajectory gt = {{0.0, {0, 0, 0}, q}, {0.1, {1, 0, 0}, q}, {0.2, {2, 0, 0}, q}};
  const Trajectory est = {{0.004, {0, 0, 0}, q}, {0.012, {0, 0, 0}, q}};
  AssociationOptions o;
  o.max_diff_s = 0.02;
  const Association nn = associate(gt, est, o);
  ASSERT_EQ(nn.size(), 2u);
  EXPECT_EQ(nn.gt_index[0], 0u);
  EXPECT_EQ(nn.gt_index[1], 0u);
  o.greedy = true;
  const Association g = associate(gt, est, o);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g.gt_index[0], 0u);
  EXPECT_EQ(g.est_index[0], 0u);  // The closer of the two.
}

TEST(Kitti, ReadsPosesWithTimes) {
  test::TempDir d;
  test::write_file(d.file("poses.txt"), "1 0 0 0 0 1 0 0 0 0 1 0\n0 -1 0 1.5 1 0 0 2 0 0 1 0.5\n");
  test::write_file(d.file("times.txt"), "0.0\n0.1\n");
  const Trajectory t = read_kitti(d.file("poses.txt"), d.file("times.txt"));
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[1].p, Eigen::Vector3d(1.5, 2, 0.5));
  EXPECT_NEAR(yaw_from_quat(t[1].q), kPi / 2, 1e-12);
  test::write_file(d.file("bad.txt"), "2 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_NE(error_of<ParseError>([&] { read_kitti(d.file("bad.txt"), d.file("times.txt")); }).find("not a rotation"),
            std::string::npos);
  test::write_file(d.file("one.txt"), "0.0\n");
  EXPECT_NE(error_of<ParseError>([&] { read_kitti(d.file("poses.txt"), d.file("one.txt")); }).find("fewer stamps"),
            std::string::npos);
}

}  // namespace fusionmap
