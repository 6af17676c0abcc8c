#include <gtest/gtest.h>

#include <cmath>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "eval/metrics.hpp"
#include "test_util.hpp"

namespace fusionmap {

using test::error_of;

TEST(Stats, HandComputed) {
  const ErrorStats s = compute_stats({1.0, 2.0, 3.0, 4.0});
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.sse, 30.0);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));  // Population std, as numpy / evo.
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_EQ(s.n, 4u);
  EXPECT_DOUBLE_EQ(compute_stats({5.0, 1.0, 3.0}).median, 3.0);
}

namespace {
Trajectory circle(int n, double dt, double t0 = 0.0) {
  Trajectory t;
  for (int i = 0; i < n; ++i) {
    const double a = 0.05 * i;
    t.push_back({t0 + i * dt, {2.0 * std::cos(a), 1.5 * std::sin(a), 0.1 * std::sin(3 * a)}, quat_from_yaw(a)});
  }
  return t;
}
}  // namespace

// A known rigid transform plus isotropic Gaussian noise of std sigma on each axis: after SE(3)
// alignment the RMSE approaches sqrt(3) sigma and the mean error sigma * 2 sqrt(2/pi).
TEST(Ate, KnownTransformPlusNoise) {
  const Trajectory gt = circle(20000, 0.01);
  Trajectory est = gt;
  const Eigen::Isometry3d T = Eigen::Translation3d(1, -1, 0.5) * quat_from_rpy(0.1, 0.05, 0.8);
  Rng r(12);
  const double sigma = 0.01;
  for (auto& p : est) {
    p.p = T.inverse() * p.p + Eigen::Vector3d(r.normal(), r.normal(), r.normal()) * sigma;
    p.q = Eigen::Quaterniond(T.linear().transpose()) * p.q;
  }
  AteOptions opt;
  opt.align = AlignMode::kSE3;
  const AteResult a = compute_ate(gt, est, opt);
  EXPECT_EQ(a.matched, gt.size());
  EXPECT_NEAR(a.translation_m.rmse / (std::sqrt(3.0) * sigma), 1.0, 0.02);
  EXPECT_NEAR(a.translation_m.mean / (sigma * 2 * std::sqrt(2 / kPi)), 1.0, 0.02);
  EXPECT_TRUE(a.alignment.R.isApprox(T.linear(), 1e-3));
  EXPECT_LT(a.rotation_deg.max, 0.05);
}

TEST(Ate, Sim3RemovesKnownScale) {
  const Trajectory gt = circle(500, 0.1);
  Trajectory est = gt;
  for (auto& p : est) p.p = 0.5 * p.p + Eigen::Vector3d(3, 3, 3);
  AteOptions opt;
  opt.align = AlignMode::kSim3;
  const AteResult a = compute_ate(gt, est, opt);
  EXPECT_NEAR(a.alignment.scale, 2.0, 1e-9);
  EXPECT_LT(a.translation_m.max, 1e-9);
  opt.align = AlignMode::kSE3;
  EXPECT_GT(compute_ate(gt, est, opt).translation_m.mean, 0.1);
}

TEST(Ate, ConstantOffsetWithoutAlignment) {
  const Trajectory gt = circle(100, 0.1);
  Trajectory est = gt;
  for (auto& p : est) p.p += Eigen::Vector3d(0.03, 0.04, 0.0);
  AteOptions opt;
  opt.align = AlignMode::kNone;
  const AteResult a = compute_ate(gt, est, opt);
  EXPECT_NEAR(a.translation_m.mean, 0.05, 1e-12);
  EXPECT_NEAR(a.translation_m.std, 0.0, 1e-12);
}

TEST(Ate, AssociationWithOffsetAndMaxDiff) {
  const Trajectory gt = circle(100, 0.1);
  Trajectory est = circle(100, 0.1, 20.0);  // Same poses, stamps 20 s later.
  AteOptions opt;
  opt.align = AlignMode::kNone;
  EXPECT_NE(error_of<Error>([&] { compute_ate(gt, est, opt); }).find("no overlap in time"), std::string::npos);
  opt.association.offset_s = -20.0;
  const AteResult a = compute_ate(gt, est, opt);
  EXPECT_EQ(a.matched, 100u);
  EXPECT_LT(a.translation_m.max, 1e-12);
  // Stamps 4 ms apart match at the default 10 ms, not at 1 ms.
  Trajectory est2 = gt;
  for (auto& p : est2) p.t += 0.004;
  opt.association.offset_s = 0;
  EXPECT_EQ(compute_ate(gt, est2, opt).matched, 100u);
  opt.association.max_diff_s = 0.001;
  EXPECT_NE(error_of<Error>([&] { compute_ate(gt, est2, opt); }).find("only 0 poses matched"), std::string::npos);
}

TEST(Ate, FirstNAlignment) {
  const Trajectory gt = circle(200, 0.1);
  Trajectory est = gt;
  // The second half drifts away; aligning on the first 50 poses leaves that drift visible.
  for (std::size_t i = 100; i < est.size(); ++i) est[i].p.x() += 0.01 * (i - 100.0);
  AteOptions opt;
  opt.align = AlignMode::kSE3;
  opt.n_align = 50;
  const AteResult a = compute_ate(gt, est, opt);
  EXPECT_LT(a.translation_errors_m[10], 1e-9);
  EXPECT_NEAR(a.translation_errors_m[199], 0.99, 1e-6);
}

namespace {
Trajectory stamped(const std::vector<double>& t) {
  Trajectory traj;
  for (std::size_t i = 0; i < t.size(); ++i) {
    traj.push_back({t[i], {static_cast<double>(i), 0, 0}, Eigen::Quaterniond::Identity()});
  }
  return traj;
}
}  // namespace

TEST(Association, EqualLengthsIterateTheEstimate) {
  // evo's associate_trajectories(ref, est) searches the ground truth for each estimate pose unless
  // the estimate is strictly longer. Iterating the estimate, both 0.004 and 0.008 find 0.0 (3 pairs);
  // iterating the ground truth, 0.1 would find nothing within 10 ms (2 pairs).
  const Trajectory gt = stamped({0.0, 0.1, 0.2});
  const Trajectory est = stamped({0.004, 0.008, 0.2});
  const Association a = associate(gt, est);
  EXPECT_EQ(a.gt_index, (std::vector<std::size_t>{0, 0, 2}));
  EXPECT_EQ(a.est_index, (std::vector<std::size_t>{0, 1, 2}));
}

TEST(Association, EqualStampsMatchTheFirstRow) {
  // Stamps in quarters of a second (exact in binary). The ground truth repeats 0.25 s in rows 1 and 2.
  AssociationOptions o;
  o.max_diff_s = 0.2;
  const Trajectory gt = stamped({0.0, 0.25, 0.25, 0.5});
  // 0.25 is in rows 1 and 2; 0.375 is 0.125 s from rows 1, 2 and 3: row 1 both times, as numpy's argmin.
  Association a = associate(gt, stamped({0.25, 0.375}), o);
  EXPECT_EQ(a.gt_index, (std::vector<std::size_t>{1, 1}));
  EXPECT_EQ(a.est_index, (std::vector<std::size_t>{0, 1}));
  // The same when the repeated stamps are the estimate's and the estimate is the longer one.
  a = associate(stamped({0.25}), gt, o);
  EXPECT_EQ(a.gt_index, (std::vector<std::size_t>{0}));
  EXPECT_EQ(a.est_index, (std::vector<std::size_t>{1}));
  // Each of two equal estimate stamps is matched (to the same ground-truth pose).
  a = associate(stamped({0.0, 0.5, 1.0, 1.5, 2.0}), stamped({0.5, 0.5, 1.5}), o);
  EXPECT_EQ(a.gt_index, (std::vector<std::size_t>{1, 1, 3}));
  EXPECT_EQ(a.est_index, (std::vector<std::size_t>{0, 1, 2}));
}

// The estimate is the ground truth seen from a frame turned by 0.8 rad about z and shifted by
// (1, -1, 0.5), plus a drift of 0.01 m per pose along its own x from pose 2 on, so that only the first
// two poses fit exactly. The first orientation (n_align = 1) or the first two positions (n_align = 2)
// then give the transform exactly, and the error of pose i is the drift, 0.01 (i - 1) m.
TEST(Ate, YawModesAlignOnOneOrTwoPoses) {
  const Trajectory gt = circle(200, 0.1);
  const Eigen::Isometry3d T = Eigen::Translation3d(1, -1, 0.5) * quat_from_yaw(0.8);
  Trajectory est = gt;
  for (std::size_t i = 0; i < est.size(); ++i) {
    est[i].p = T.inverse() * gt[i].p + Eigen::Vector3d(0.01 * std::max(0.0, i - 1.0), 0, 0);
    est[i].q = Eigen::Quaterniond(T.linear().transpose()) * gt[i].q;
  }
  AteOptions opt;
  opt.align = AlignMode::kPosYaw;
  for (std::size_t n : {1u, 2u}) {
    opt.n_align = n;
    const AteResult a = compute_ate(gt, est, opt);
    EXPECT_TRUE(a.alignment.R.isApprox(T.linear(), 1e-12)) << n;
    EXPECT_TRUE(a.alignment.t.isApprox(Eigen::Vector3d(1, -1, 0.5), 1e-12)) << n;
    EXPECT_LT(a.translation_errors_m[0], 1e-12);
    EXPECT_NEAR(a.translation_errors_m[51], 0.5, 1e-12);
  }
  // se2 leaves z alone: the 0.5 m height offset stays in every error.
  opt.align = AlignMode::kSE2;
  opt.n_align = 1;
  const AteResult s = compute_ate(gt, est, opt);
  EXPECT_TRUE(s.alignment.t.isApprox(Eigen::Vector3d(1, -1, 0), 1e-12));
  EXPECT_NEAR(s.translation_errors_m[0], 0.5, 1e-12);
  // se3 and sim3 need three poses.
  for (AlignMode m : {AlignMode::kSE3, AlignMode::kSim3}) {
    opt.align = m;
    opt.n_align = 2;
    EXPECT_NE(error_of<Error>([&] { compute_ate(gt, est, opt); }).find("needs at least 3 poses, n_align is 2"),
              std::string::npos);
  }
}

}  // namespace fusionmap
