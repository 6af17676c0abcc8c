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
  // Delta in metres, pairs chosen on the estimate (evo's default), whose frames are 0.11 m apart:
  // the path first reaches 1 m at frame 10 (1.10 m; 0.99 m at 9), so frames 10, 20, ..., 100 are
  // recorded (frame 0 never is): 10 indices, 9 consecutive pairs, each 1.0 m on the ground truth
  // against 1.1 m, error 0.1 m.
  o.delta = 1.0;
  o.unit = DeltaUnit::kMetres;
  const RpeResult m = compute_rpe(gt, est, o);
  EXPECT_EQ(m.pairs, 9u);
  EXPECT_NEAR(m.translation_m.mean, 0.1, 1e-9);
  // All pairs: from each i the estimate's path nearest 1 m is 9 frames on (0.99 m, 0.01 off; 10 frames
  // is 1.10 m, 0.1 off), which exists for i <= 91: 92 pairs, each 0.9 m on the ground truth against
  // 0.99 m, error 0.09 m. From i = 92 the longest path left is 0.88 m, more than 0.1 m short.
  o.all_pairs = true;
  const RpeResult a = compute_rpe(gt, est, o);
  EXPECT_EQ(a.pairs, 92u);
  EXPECT_NEAR(a.translation_m.mean, 0.09, 1e-9);
  EXPECT_NEAR(a.translation_m.std, 0.0, 1e-9);
  // Seconds: 0.5 s = 5 frames.
  o = RpeOptions{0.5, DeltaUnit::kSeconds, false};
  EXPECT_NEAR(compute_rpe(gt, est, o).translation_m.mean, 0.05, 1e-9);
}

namespace {
/// Poses along x with identity orientations, 0.1 s apart.
Trajectory along_x(const std::vector<double>& x) {
  Trajectory t;
  for (std::size_t i = 0; i < x.size(); ++i) {
    t.push_back({0.1 * static_cast<double>(i), {x[i], 0, 0}, Eigen::Quaterniond::Identity()});
  }
  return t;
}
}  // namespace

// Eight hand-made poses, every step a multiple of 1/16 m (exact in binary), delta 1 m. With identity
// orientations the translation error of a pair is |est path - gt path| between its ends.
//   index          0    1     2     3     4    5    6    7
//   ground truth   0    0.5   1     1.25  2    2.5  3.5  4
//   estimate       0    0.75  1.25  1.75  2    3    3.5  4.0625
TEST(Rpe, HandMadeMetrePairsAsEvo) {
  const Trajectory gt = along_x({0, 0.5, 1, 1.25, 2, 2.5, 3.5, 4});
  const Trajectory est = along_x({0, 0.75, 1.25, 1.75, 2, 3, 3.5, 4.0625});
  RpeOptions o{1.0, DeltaUnit::kMetres, false};
  // Consecutive, on the estimate: sums 0.75, 1.25 -> record 2, reset; 0.5, 0.75, 1.75 -> record 5;
  // 0.5, 1.0625 -> record 7. Pairs (2,5): gt 1.5 m, est 1.75 m -> 0.25; (5,7): gt 1.5, est 1.0625 -> 0.4375.
  EXPECT_EQ(rpe_pairs(est, o), (PosePairs{{2, 5}, {5, 7}}));
  RpeResult r = compute_rpe(gt, est, o);
  EXPECT_EQ(r.pairs, 2u);
  EXPECT_NEAR(r.translation_m.mean, 0.34375, 1e-12);
  EXPECT_NEAR(r.translation_m.rmse, std::sqrt((0.25 * 0.25 + 0.4375 * 0.4375) / 2), 1e-12);
  // Consecutive, on the ground truth: 0.5, 1 -> 2; 0.25, 1 -> 4; 0.5, 1.5 -> 6; 0.5 left over.
  // (2,4): gt 1, est 0.75 -> 0.25; (4,6): gt 1.5, est 1.5 -> 0.
  o.pairs_from_reference = true;
  EXPECT_EQ(rpe_pairs(gt, o), (PosePairs{{2, 4}, {4, 6}}));
  r = compute_rpe(gt, est, o);
  EXPECT_EQ(r.pairs, 2u);
  EXPECT_NEAR(r.translation_m.mean, 0.125, 1e-12);
  EXPECT_NEAR(r.translation_m.rmse, std::sqrt(0.0625 / 2), 1e-12);
  // All pairs, on the estimate, tolerance 0.1 m: from 0 the nearest are 0.75 and 1.25 (a tie, the
  // first kept: 0.25 off, out); from 1: 1.0 at 3; from 2: 0.75 at 4 (out); from 3: 1.25 at 5 (out);
  // from 4: 1.0 at 5; from 5: 1.0625 at 7 (0.0625 off, in); from 6: 0.5625 (out).
  // (1,3): gt 0.75, est 1 -> 0.25; (4,5): gt 0.5, est 1 -> 0.5; (5,7): 0.4375.
  o = RpeOptions{1.0, DeltaUnit::kMetres, true};
  EXPECT_EQ(rpe_pairs(est, o), (PosePairs{{1, 3}, {4, 5}, {5, 7}}));
  r = compute_rpe(gt, est, o);
  EXPECT_NEAR(r.translation_m.mean, (0.25 + 0.5 + 0.4375) / 3, 1e-12);
  EXPECT_NEAR(r.translation_m.rmse, std::sqrt((0.0625 + 0.25 + 0.19140625) / 3), 1e-12);
  // All pairs, on the ground truth: (0,2) exact; from 1: 0.75 (out); (2,4) exact; from 3: 0.75 / 1.25
  // (out); from 4: 0.5 / 1.5 (out); (5,6) exact; from 6: 0.5 (out).
  // (0,2): gt 1, est 1.25 -> 0.25; (2,4): 0.25; (5,6): gt 1, est 0.5 -> 0.5.
  o.pairs_from_reference = true;
  EXPECT_EQ(rpe_pairs(gt, o), (PosePairs{{0, 2}, {2, 4}, {5, 6}}));
  r = compute_rpe(gt, est, o);
  EXPECT_NEAR(r.translation_m.mean, 1.0 / 3, 1e-12);
  EXPECT_NEAR(r.translation_m.rmse, std::sqrt(0.125), 1e-12);
}

TEST(Rpe, AllPairsInMetresTakeTheFirstOfTwoEquallyNearPoses) {
  // From pose 0, poses 1 and 2 are 0.0625 m either side of 1 m: pose 1 is taken. From pose 1 the
  // only candidate is 0.125 m away, 0.875 m off.
  const Trajectory t = along_x({0, 0.9375, 1.0625});
  EXPECT_EQ(rpe_pairs(t, RpeOptions{1.0, DeltaUnit::kMetres, true}), (PosePairs{{0, 1}}));
  // A pose that does not move repeats the path length: of poses 1 and 2, both 0.9375 m on, the first.
  EXPECT_EQ(rpe_pairs(along_x({0, 0.9375, 0.9375, 1.5}), RpeOptions{1.0, DeltaUnit::kMetres, true}), (PosePairs{{0, 1}}));
  // A tolerance of 5 % of delta keeps neither.
  RpeOptions o{1.0, DeltaUnit::kMetres, true};
  o.rel_delta_tol = 0.05;
  EXPECT_TRUE(rpe_pairs(t, o).empty());
  EXPECT_NE(error_of<Error>([&] { compute_rpe(t, t, o); }).find("no pose pair is 1 m apart on the estimate"),
            std::string::npos);
}

TEST(Rpe, FramePairsAsEvo) {
  const Trajectory t = straight(8);
  EXPECT_EQ(rpe_pairs(t, RpeOptions{3, DeltaUnit::kFrames, false}), (PosePairs{{0, 3}, {3, 6}}));
  EXPECT_EQ(rpe_pairs(t, RpeOptions{3, DeltaUnit::kFrames, true}), (PosePairs{{0, 3}, {1, 4}, {2, 5}, {3, 6}, {4, 7}}));
  EXPECT_NE(error_of<Error>([&] { rpe_pairs(t, RpeOptions{1.5, DeltaUnit::kFrames, false}); }).find("whole number"),
            std::string::npos);
}

TEST(Rpe, SecondPairsUseTheChosenTrajectorysStamps) {
  // Matched pose for pose, but the estimate's second stamp is 0.9 s.
  Trajectory gt = straight(4), est = straight(4);
  for (std::size_t i = 0; i < 4; ++i) gt[i].t = est[i].t = static_cast<double>(i);
  est[1].t = 0.9;
  const RpeOptions o{1.0, DeltaUnit::kSeconds, false};
  EXPECT_EQ(rpe_pairs(est, o), (PosePairs{{0, 2}, {2, 3}}));
  EXPECT_EQ(rpe_pairs(gt, o), (PosePairs{{0, 1}, {1, 2}, {2, 3}}));
  RpeOptions all = o;
  all.all_pairs = true;
  EXPECT_EQ(rpe_pairs(est, all), (PosePairs{{0, 2}, {1, 2}, {2, 3}}));
  RpeOptions ref = o;
  ref.pairs_from_reference = true;
  EXPECT_EQ(compute_rpe(gt, est, ref).pairs, 3u);
  EXPECT_EQ(compute_rpe(gt, est, o).pairs, 2u);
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
