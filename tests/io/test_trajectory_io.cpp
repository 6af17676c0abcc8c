#include <gtest/gtest.h>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "io/trajectory_io.hpp"
#include "test_util.hpp"

namespace fusionmap {

using test::error_of;
using test::TempDir;
using test::write_file;

namespace {
Trajectory sample_trajectory() {
  Trajectory t;
  for (int i = 0; i < 50; ++i) {
    StampedPose p;
    p.t = 100.0 + 0.1 * i;
    p.p = {std::sin(0.1 * i), 0.01 * i, -0.5 + 0.001 * i};
    p.q = quat_from_rpy(0.01 * i, -0.02 * i, 0.3 * i);
    t.push_back(p);
  }
  return t;
}
}  // namespace

TEST(TrajectoryIo, TumRoundTrip) {
  TempDir d;
  const Trajectory a = sample_trajectory();
  write_tum(d.file("t.txt"), a);
  const Trajectory b = read_tum(d.file("t.txt"));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].t, b[i].t, 1e-9);
    EXPECT_LT((a[i].p - b[i].p).norm(), 1e-8);
    EXPECT_LT(a[i].q.angularDistance(b[i].q), 1e-8);
  }
  // Writing what was read gives the same bytes.
  write_tum(d.file("t2.txt"), b);
  EXPECT_EQ(test::read_file(d.file("t.txt")), test::read_file(d.file("t2.txt")));
}

TEST(TrajectoryIo, TumAcceptsCommentsCommasAndTabs) {
  TempDir d;
  write_file(d.file("t.txt"), "# header\n1.0 0 0 0 0 0 0 1\n\n2.0,1,2,3,0,0,0,1\n3.0\t1\t2\t3\t0\t0\t0.7071068\t0.7071068\n");
  const Trajectory t = read_tum(d.file("t.txt"));
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[1].p, Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(yaw_from_quat(t[2].q), kPi / 2, 1e-6);
}

TEST(TrajectoryIo, TumBadInputNamesLineAndField) {
  TempDir d;
  write_file(d.file("cols.txt"), "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n");
  EXPECT_NE(error_of<ParseError>([&] { read_tum(d.file("cols.txt")); }).find("cols.txt:2: expected 8 fields"),
            std::string::npos);
  write_file(d.file("nan.txt"), "1 nan 0 0 0 0 0 1\n");
  EXPECT_NE(error_of<ParseError>([&] { read_tum(d.file("nan.txt")); }).find("nan.txt:1: field 'tx'"),
            std::string::npos);
  write_file(d.file("quat.txt"), "1 0 0 0 0 0 0 2\n");
  EXPECT_NE(error_of<ParseError>([&] { read_tum(d.file("quat.txt")); }).find("quaternion norm is 2.000000"),
            std::string::npos);
  write_file(d.file("dup.txt"), "1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n");
  EXPECT_NE(error_of<ParseError>([&] { read_tum(d.file("dup.txt")); }).find("dup.txt:2: field 't'"),
            std::string::npos);
  write_file(d.file("back.txt"), "2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n");
  EXPECT_NE(error_of<ParseError>([&] { read_tum(d.file("back.txt")); }).find("does not increase"), std::string::npos);
  EXPECT_NE(error_of<Error>([&] { read_tum(d.file("none.txt")); }).find("none.txt: file not found"), std::string::npos);
}

TEST(TrajectoryIo, TumNormalisesNearlyUnitQuaternion) {
  TempDir d;
  write_file(d.file("t.txt"), "1 0 0 0 0 0 0 1.0005\n");
  EXPECT_NEAR(read_tum(d.file("t.txt"))[0].q.norm(), 1.0, 1e-12);
}

TEST(TrajectoryIo, EurocGroundTruth) {
  TempDir d;
  write_file(d.file("gt.csv"),
             "#timestamp [ns], p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z []\n"
             "1403636579758555392,4.688,-1.786,0.783,0.534,-0.153,-0.827,-0.082\n"
             "1403636579763555584,4.688,-1.786,0.787,0.534,-0.153,-0.827,-0.082,0.1,0.2\n");
  const Trajectory t = read_trajectory(d.file("gt.csv"));
  ASSERT_EQ(t.size(), 2u);
  // Seconds as a double near 1.4e9 resolve about 0.24 us.
  EXPECT_NEAR(t[0].t, 1403636579.758555392, 1e-6);
  EXPECT_NEAR(t[1].t - t[0].t, 0.005000192, 1e-6);
  EXPECT_NEAR(t[0].q.w(), 0.534 / Eigen::Vector4d(0.534, -0.153, -0.827, -0.082).norm(), 1e-9);
  write_file(d.file("bad.csv"), "abc,1,2,3,1,0,0,0\n");
  EXPECT_NE(error_of<ParseError>([&] { read_euroc_groundtruth(d.file("bad.csv")); }).find("bad.csv:1: field 'timestamp_ns'"),
            std::string::npos);
}

TEST(TrajectoryIo, EvaluationInputAcceptsEqualStamps) {
  TempDir d;
  write_file(d.file("dup.txt"), "1 0 0 0 0 0 0 1\n2 1 0 0 0 0 0 1\n2 2 0 0 0 0 0 1\n2 3 0 0 0 0 0 1\n3 4 0 0 0 0 0 1\n");
  const StampOptions eval{StampOrder::kNonDecreasing, std::nullopt};
  const Trajectory t = read_tum(d.file("dup.txt"), eval);
  ASSERT_EQ(t.size(), 5u);
  EXPECT_EQ(count_duplicate_stamps(t), 2u);
  EXPECT_EQ(t[2].p.x(), 2.0);
  // Fusion input stays strict.
  EXPECT_NE(error_of<ParseError>([&] { read_tum(d.file("dup.txt")); }).find("dup.txt:3: field 't'"), std::string::npos);
  // Going back is an error in both, naming the file and the line.
  write_file(d.file("back.txt"), "1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n0.5 0 0 0 0 0 0 1\n");
  EXPECT_NE(error_of<ParseError>([&] { read_tum(d.file("back.txt"), eval); })
                .find("back.txt:3: field 't': timestamp 0.5 is before the previous one (1)"),
            std::string::npos);
  write_file(d.file("back.csv"), "20,0,0,0,1,0,0,0\n20,0,0,0,1,0,0,0\n10,0,0,0,1,0,0,0\n");
  EXPECT_NE(error_of<ParseError>([&] { read_trajectory(d.file("back.csv"), eval); })
                .find("back.csv:3: field 'timestamp_ns': timestamp 10 is before"),
            std::string::npos);
  EXPECT_EQ(count_duplicate_stamps(read_trajectory(d.file("dup.txt"), eval)), 2u);
}

TEST(TrajectoryIo, EurocStampsOneNanosecondApartStayDistinct) {
  TempDir d;
  write_file(d.file("gt.csv"),
             "#timestamp [ns], p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z []\n"
             "1400000000000000000,0,0,0,1,0,0,0\n"
             "1400000000000000001,0,0,0,1,0,0,0\n"
             "1400000000000000003,0,0,0,1,0,0,0\n");
  EXPECT_EQ(first_stamp_ns(d.file("gt.csv")), 1400000000000000000);
  const StampOptions eval{StampOrder::kNonDecreasing, 1400000000000000000};
  const Trajectory t = read_euroc_groundtruth(d.file("gt.csv"), eval);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0].t, 0.0);
  EXPECT_EQ(t[1].t, 1e-9);
  EXPECT_EQ(t[2].t, 3e-9);
  EXPECT_EQ(count_duplicate_stamps(t), 0u);
  // As seconds since the Unix epoch the three fall on one double (1.4e9 s resolves 0.24 us): false
  // duplicates, which the strict reader rejects.
  EXPECT_EQ(count_duplicate_stamps(read_euroc_groundtruth(d.file("gt.csv"), {StampOrder::kNonDecreasing, std::nullopt})), 2u);
  EXPECT_NE(error_of<ParseError>([&] { read_euroc_groundtruth(d.file("gt.csv")); }).find("does not increase"),
            std::string::npos);
}

TEST(TrajectoryIo, DecimalStampsAreReadExactlyAgainstAnOrigin) {
  TempDir d;
  // 1 ns apart at 1.4e9 s; an exponent falls back to a double; 9 decimals at most are exact.
  write_file(d.file("t.txt"),
             "# t tx ty tz qx qy qz qw\n1400000000.000000000 0 0 0 0 0 0 1\n1400000000.000000001 0 0 0 0 0 0 1\n"
             "1400000000.5 0 0 0 0 0 0 1\n1.400000001e9 0 0 0 0 0 0 1\n");
  EXPECT_EQ(first_stamp_ns(d.file("t.txt")), 1400000000000000000);
  const Trajectory t = read_tum(d.file("t.txt"), {StampOrder::kNonDecreasing, 1400000000000000000});
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t[0].t, 0.0);
  EXPECT_EQ(t[1].t, 1e-9);
  EXPECT_EQ(t[2].t, 0.5);
  EXPECT_EQ(t[3].t, 1.0);
  // The origin may be any stamp: 0.25 s after the first gives negative times before it.
  EXPECT_EQ(read_tum(d.file("t.txt"), {StampOrder::kNonDecreasing, 1400000000250000000})[0].t, -0.25);
  // KITTI times too.
  write_file(d.file("poses.txt"), "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 0\n");
  write_file(d.file("times.txt"), "100.000000002\n100.000000002\n");
  EXPECT_EQ(first_stamp_ns(d.file("times.txt")), 100000000002);
  const Trajectory k = read_kitti(d.file("poses.txt"), d.file("times.txt"), {StampOrder::kNonDecreasing, 100000000000});
  ASSERT_EQ(k.size(), 2u);
  EXPECT_EQ(k[1].t, 2e-9);
  EXPECT_EQ(count_duplicate_stamps(k), 1u);
  // Without an origin the stamps are the file's seconds, as before.
  EXPECT_EQ(read_tum(d.file("t.txt"), {StampOrder::kNonDecreasing, std::nullopt})[2].t, 1400000000.5);
  write_file(d.file("empty.txt"), "# nothing\n\n");
  EXPECT_NE(error_of<Error>([&] { first_stamp_ns(d.file("empty.txt")); }).find("empty.txt: no poses"), std::string::npos);
}

}  // namespace fusionmap
