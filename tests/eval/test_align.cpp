#include <gtest/gtest.h>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "eval/align.hpp"
#include "test_util.hpp"

namespace fusionmap {

using test::error_of;

namespace {
std::vector<Eigen::Vector3d> cloud(int n, uint64_t seed, bool planar = false) {
  Rng r(seed);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) p.emplace_back(r.uniform(-3, 3), r.uniform(-2, 2), planar ? 0.0 : r.uniform(-1, 1));
  return p;
}
std::vector<Eigen::Vector3d> transform(const std::vector<Eigen::Vector3d>& p, const Eigen::Matrix3d& R,
                                       const Eigen::Vector3d& t, double s) {
  std::vector<Eigen::Vector3d> q;
  for (const auto& x : p) q.push_back(s * R * x + t);
  return q;
}
}  // namespace

TEST(Align, Se3RecoversKnownTransform) {
  const auto est = cloud(50, 1);
  const Eigen::Matrix3d R = quat_from_rpy(0.2, -0.1, 1.3).toRotationMatrix();
  const Eigen::Vector3d t(1.0, -2.0, 0.5);
  const auto gt = transform(est, R, t, 1.0);
  const Alignment a = umeyama(est, gt, false);
  EXPECT_TRUE(a.R.isApprox(R, 1e-10));
  EXPECT_TRUE(a.t.isApprox(t, 1e-10));
  EXPECT_DOUBLE_EQ(a.scale, 1.0);
}

TEST(Align, Sim3RecoversKnownScale) {
  const auto est = cloud(50, 2);
  const Eigen::Matrix3d R = quat_from_rpy(-0.3, 0.4, -2.0).toRotationMatrix();
  const auto gt = transform(est, R, Eigen::Vector3d(0.1, 0.2, 0.3), 2.5);
  const Alignment a = umeyama(est, gt, true);
  EXPECT_NEAR(a.scale, 2.5, 1e-10);
  EXPECT_TRUE(a.R.isApprox(R, 1e-10));
  for (std::size_t i = 0; i < est.size(); ++i) EXPECT_LT((a.apply(est[i]) - gt[i]).norm(), 1e-9);
}

TEST(Align, ReflectionIsNotReturned) {
  // A mirrored point set: the best proper rotation, never a reflection.
  auto est = cloud(30, 3);
  auto gt = est;
  for (auto& p : gt) p.z() = -p.z();
  const Alignment a = umeyama(est, gt, false);
  EXPECT_NEAR(a.R.determinant(), 1.0, 1e-12);
}

TEST(Align, YawOnlyModes) {
  const auto est = cloud(40, 4);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const auto gt = transform(est, R, Eigen::Vector3d(1, 2, 3), 1.0);
  const Alignment posyaw = align_yaw(est, gt, true);
  EXPECT_TRUE(posyaw.R.isApprox(R, 1e-10));
  EXPECT_TRUE(posyaw.t.isApprox(Eigen::Vector3d(1, 2, 3), 1e-10));
  const Alignment se2 = align_yaw(est, gt, false);
  EXPECT_TRUE(se2.R.isApprox(R, 1e-10));
  EXPECT_NEAR(se2.t.z(), 0.0, 1e-15);
  EXPECT_TRUE(se2.t.head<2>().isApprox(Eigen::Vector2d(1, 2), 1e-10));
}

TEST(Align, OriginMakesFirstPosesEqual) {
  const auto est = cloud(10, 5);
  const Eigen::Quaterniond qe = quat_from_yaw(0.3), qg = quat_from_yaw(-1.0);
  const auto gt = transform(est, (qg * qe.conjugate()).toRotationMatrix(), Eigen::Vector3d(4, 5, 6), 1.0);
  const Alignment a = align(AlignMode::kOrigin, est, gt, qe, qg);
  EXPECT_LT((a.apply(est[0]) - gt[0]).norm(), 1e-12);
  EXPECT_LT((a.apply(est[7]) - gt[7]).norm(), 1e-9);
}

TEST(Align, DegenerateInputsAreClearErrors) {
  const auto est = cloud(2, 6);
  EXPECT_NE(error_of<Error>([&] { umeyama(est, est, false); }).find("at least 3 matched poses, got 2"),
            std::string::npos);
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(0.1 * i, 0.2 * i, 0.05 * i);
  EXPECT_NE(error_of<Error>([&] { umeyama(line, line, true); }).find("collinear"), std::string::npos);
  EXPECT_NE(error_of<Error>([] { parse_align_mode("sim2"); }).find("unknown alignment mode 'sim2'"), std::string::npos);
}

TEST(Align, PosYawOnOnePoseTakesTheYawOfTheFirstOrientations) {
  // Both first orientations share the same tilt T after their yaw (0.3 and -1.0 rad), so the yaw
  // between them is exactly -1.3 rad (rpg's posyaw with n_aligned = 1), and the translation makes
  // the first positions equal: t = gt0 - Rz(-1.3) est0.
  const Eigen::Quaterniond tilt = quat_from_rpy(0.1, -0.2, 0.0);
  const Eigen::Quaterniond qe = quat_from_yaw(0.3) * tilt, qg = quat_from_yaw(-1.0) * tilt;
  const Eigen::Vector3d e0(1, 2, 3), g0(4, 5, 6);
  const double c = std::cos(-1.3), s = std::sin(-1.3);
  const Eigen::Vector3d t = g0 - Eigen::Vector3d(c * 1 - s * 2, s * 1 + c * 2, 3);
  const Alignment posyaw = align(AlignMode::kPosYaw, {e0}, {g0}, qe, qg);
  EXPECT_TRUE(posyaw.R.isApprox(Eigen::AngleAxisd(-1.3, Eigen::Vector3d::UnitZ()).toRotationMatrix(), 1e-12));
  EXPECT_TRUE(posyaw.t.isApprox(t, 1e-12));
  EXPECT_LT((posyaw.apply(e0) - g0).norm(), 1e-12);
  const Alignment se2 = align(AlignMode::kSE2, {e0}, {g0}, qe, qg);
  EXPECT_TRUE(se2.R.isApprox(posyaw.R, 1e-12));
  EXPECT_TRUE(se2.t.isApprox(Eigen::Vector3d(t.x(), t.y(), 0.0), 1e-12));
}

TEST(Align, YawModesOnTwoPositions) {
  // (0,0,0) -> (5,5,1) and (1,0,0) -> (5,6,1): a quarter turn and the shift (5, 5, 1). The
  // orientations are not used with two or more poses.
  const Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  const Alignment a = align(AlignMode::kPosYaw, {{0, 0, 0}, {1, 0, 0}}, {{5, 5, 1}, {5, 6, 1}}, q, q);
  EXPECT_TRUE(a.R.isApprox(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix(), 1e-12));
  EXPECT_TRUE(a.t.isApprox(Eigen::Vector3d(5, 5, 1), 1e-12));
  // Two positions on the same vertical line give no yaw.
  EXPECT_NE(error_of<Error>([&] { align(AlignMode::kSE2, {{0, 0, 0}, {0, 0, 1}}, {{1, 1, 0}, {1, 1, 1}}, q, q); })
                .find("do not span the x-y plane"),
            std::string::npos);
  // se3 / sim3 need three.
  for (AlignMode m : {AlignMode::kSE3, AlignMode::kSim3}) {
    EXPECT_NE(error_of<Error>([&] { align(m, {{0, 0, 0}, {1, 0, 0}}, {{5, 5, 1}, {5, 6, 1}}, q, q); })
                  .find("at least 3 matched poses, got 2"),
              std::string::npos);
    EXPECT_NE(error_of<Error>([&] { align(m, {{0, 0, 0}}, {{5, 5, 1}}, q, q); }).find("got 1"), std::string::npos);
  }
}

TEST(Align, ModeNamesRoundTrip) {
  for (const char* n : {"none", "origin", "se2", "se3", "sim3", "posyaw"}) EXPECT_EQ(to_string(parse_align_mode(n)), n);
}

}  // namespace fusionmap

namespace fusionmap {
namespace {

// An odometry in its own frame, moved onto the ground truth's first pose: the first poses then
// agree, and the odometry's own motion is kept.
TEST(Align, StartedAtTruthPutsTheFirstPoseOnTheTruthAndKeepsTheMotion) {
  Trajectory est, gt;
  for (int k = 0; k < 5; ++k) {
    StampedPose e;
    e.t = 0.1 * k;
    e.p = {0.2 * k, 0.0, 0.0};
    est.push_back(e);
    StampedPose g;
    g.t = 0.1 * k + 0.001;
    g.p = {1.0, 2.0, 0.0};
    g.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
    gt.push_back(g);
  }
  const Trajectory out = started_at_truth(est, gt);
  ASSERT_EQ(out.size(), est.size());
  EXPECT_TRUE(out.front().T().isApprox(gt.front().T(), 1e-12));
  for (std::size_t k = 1; k < out.size(); ++k) {
    const Eigen::Isometry3d rel_out = out[k - 1].T().inverse() * out[k].T();
    const Eigen::Isometry3d rel_est = est[k - 1].T().inverse() * est[k].T();
    EXPECT_TRUE(rel_out.isApprox(rel_est, 1e-12)) << k;
  }
  EXPECT_NEAR(out[1].p.x(), 1.0 + 0.2 * std::cos(0.5), 1e-12);
  EXPECT_NEAR(out[1].p.y(), 2.0 + 0.2 * std::sin(0.5), 1e-12);
}

}  // namespace
}  // namespace fusionmap
