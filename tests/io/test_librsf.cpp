// libRSF recordings: the Labyrinth UWB dataset carried in tests/data/labyrinth-uwb imported as a
// fusionmap dataset, malformed lines refused with the file and line, and the imported dataset fused.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "core/error.hpp"
#include "fusion/config.hpp"
#include "fusion/runner.hpp"
#include "fusion/sensor_set.hpp"
#include "io/dataset.hpp"
#include "io/librsf.hpp"
#include "test_util.hpp"

namespace fusionmap {

using test::error_of;
using test::TempDir;
using test::write_file;

namespace {

const std::string kDir = std::string(FUSIONMAP_TEST_DATA_DIR) + "/labyrinth-uwb";
const std::string kInput = kDir + "/Indoor_UWB_Input.txt";
const std::string kTruth = kDir + "/Indoor_UWB_GT.txt";

/// The reading options `fuse` uses for IPS ranges and wheel speeds without an IMU.
DatasetReadOptions ranges_and_speeds(bool groundtruth) {
  DatasetReadOptions ro;
  ro.groundtruth = groundtruth;
  ro.ranges = ro.require_ranges = true;
  ro.ips = false;
  ro.wheel_input = WheelInput::kSpeeds;
  ro.imu = false;
  return ro;
}

const char* kRange = "range2 0.1 2.0 0.01 -0.02 -0.01 105 0\n";
const char* kOdom = "odom2diff 0.1 0.3 0.31 0 0.0785 0.0001 0.0001 0.0001\n";

/// The ParseError message for a file with this text ("" when it reads).
std::string parse_error(const TempDir& dir, const std::string& text) {
  const std::string path = dir.file("bad.txt");
  write_file(path, text);
  return error_of<ParseError>([&] { read_librsf(path); });
}

}  // namespace

TEST(LibRsf, ReadsTheLabyrinthRecording) {
  const RsfRecording in = read_librsf(kInput);
  EXPECT_EQ(in.ranges.size(), 233u);
  EXPECT_EQ(in.odometry.size(), 233u);
  EXPECT_TRUE(in.points.empty());
  const RsfRecording gt = read_librsf(kTruth);
  EXPECT_EQ(gt.points.size(), 233u);
  EXPECT_TRUE(gt.ranges.empty());
  // First and last lines, as in the files.
  EXPECT_DOUBLE_EQ(in.ranges.front().t, 0.127943992614746);
  EXPECT_DOUBLE_EQ(in.ranges.front().range_m, 2.95522014829822);
  EXPECT_EQ(in.ranges.back().anchor_id, 108);
  EXPECT_DOUBLE_EQ(in.odometry.back().v_left_mps, 0.362876643660957);  // Column 3: libRSF's vx - b vyaw.
  EXPECT_DOUBLE_EQ(in.odometry.back().v_right_mps, 0.40639010122033);
  EXPECT_DOUBLE_EQ(gt.points.back().p.x(), 0.1763950791323);
  EXPECT_DOUBLE_EQ(gt.points.back().p.y(), 0.354996161516054);
}

TEST(LibRsf, ImportsTheLabyrinthRecordingAsADataset) {
  TempDir tmp;
  const std::string out = tmp.file("labyrinth");
  RsfImportOptions opt;
  opt.truth = kTruth;
  const RsfImport imp = import_librsf(kInput, out, opt);
  EXPECT_EQ(imp.dataset.ips_ranges.size(), 233u);
  EXPECT_EQ(imp.dataset.wheel_speeds.size(), 233u);
  EXPECT_EQ(imp.dataset.groundtruth.size(), 233u);
  ASSERT_TRUE(imp.wheelbase_m.has_value());
  EXPECT_DOUBLE_EQ(*imp.wheelbase_m, 2 * 0.0785);
  EXPECT_EQ(imp.lateral_speeds_dropped, 0);
  EXPECT_EQ(imp.files, (std::vector<std::string>{"calibration.yaml", "ips_ranges.csv", "wheel_speeds.csv", "groundtruth.txt"}));

  // Read back as `fuse` and `eval` would.
  const Dataset d = read_dataset(out, ranges_and_speeds(true));
  ASSERT_EQ(d.ips_ranges.size(), 233u);
  ASSERT_EQ(d.wheel_speeds.size(), 233u);
  ASSERT_EQ(d.groundtruth.size(), 233u);
  EXPECT_DOUBLE_EQ(d.calibration.wheelbase_m, 2 * 0.0785);
  EXPECT_TRUE(d.calibration.beacons.empty());
  EXPECT_EQ(d.calibration.p_hedge_in_base, Eigen::Vector3d::Zero());

  // Four anchors, at the positions in the file, z = 0.
  const std::map<int, Eigen::Vector3d> expected{
      {105, {-0.02, -0.01, 0}}, {107, {-0.02, 2.365, 0}}, {108, {2.385, 2.36, 0}}, {109, {2.385, -0.005, 0}}};
  std::map<int, Eigen::Vector3d> anchors;
  for (const IpsRange& r : d.ips_ranges) {
    ASSERT_TRUE(r.anchor_in_map.has_value());
    EXPECT_TRUE(r.valid);
    EXPECT_EQ(r.time_since_emission_s, 0.0);
    EXPECT_DOUBLE_EQ(r.variance_m2, 0.01);
    anchors.emplace(r.beacon_address, *r.anchor_in_map);
    EXPECT_EQ(*r.anchor_in_map, expected.at(r.beacon_address)) << r.beacon_address;
  }
  EXPECT_EQ(anchors.size(), 4u);
  EXPECT_EQ(imp.anchors, expected);
  EXPECT_NEAR(d.ips_ranges.front().t, 0.127944, 1e-6);
  EXPECT_NEAR(d.ips_ranges.front().distance_m, 2.9552, 1e-4);

  // Left is the first wheel column (libRSF's vx - b vyaw), right the second: line 244 of the input,
  // "odom2diff 1.4079258441925 0.0399653870383646 0.0481926672512633 0 0.0785 ...".
  const WheelSpeeds& w = d.wheel_speeds[10];
  EXPECT_NEAR(w.t, 1.407926, 1e-6);
  EXPECT_NEAR(w.left_mps, 0.039965, 1e-6);
  EXPECT_NEAR(w.right_mps, 0.048193, 1e-6);
  EXPECT_DOUBLE_EQ(w.left_var, 1e-4);
  EXPECT_DOUBLE_EQ(w.right_var, 1e-4);

  // The truth: positions, z = 0, no orientation.
  EXPECT_NEAR(d.groundtruth.front().p.x(), 1.65205474853516, 1e-9);
  EXPECT_NEAR(d.groundtruth.front().p.y(), 2.2191780090332, 1e-9);
  EXPECT_EQ(d.groundtruth.back().p.z(), 0.0);
  EXPECT_TRUE(d.groundtruth.back().q.isApprox(Eigen::Quaterniond::Identity()));
}

TEST(LibRsf, NeverOverwritesAnImportUnlessForced) {
  TempDir tmp;
  const std::string out = tmp.file("ds");
  RsfImportOptions opt;
  opt.truth = kTruth;
  import_librsf(kInput, out, opt);
  const std::string e = error_of<Error>([&] { import_librsf(kInput, out, opt); });
  EXPECT_NE(e.find(out), std::string::npos) << e;
  EXPECT_NE(e.find("--force"), std::string::npos) << e;
  // With --force, and without the truth this time: the old groundtruth.txt must not stay behind.
  RsfImportOptions force;
  force.force = true;
  const RsfImport imp = import_librsf(kInput, out, force);
  EXPECT_TRUE(imp.dataset.groundtruth.empty());
  EXPECT_FALSE(std::filesystem::exists(out + "/groundtruth.txt"));
  EXPECT_TRUE(std::filesystem::exists(out + "/ips_ranges.csv"));
  // An existing empty directory is fine.
  std::filesystem::create_directories(tmp.file("empty"));
  EXPECT_NO_THROW(import_librsf(kInput, tmp.file("empty")));
}

TEST(LibRsf, BadInputWritesNothing) {
  TempDir tmp;
  write_file(tmp.file("in.txt"), std::string(kRange) + "range2 0.2 nan 0.01 0 0 105 0\n");
  const std::string out = tmp.file("ds");
  EXPECT_NE(error_of<ParseError>([&] { import_librsf(tmp.file("in.txt"), out); }), "");
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(LibRsf, MalformedLinesNameTheFileAndLine) {
  TempDir dir;
  const std::string f = dir.file("bad.txt");
  auto expect = [&](const std::string& text, const std::string& line, const std::string& why) {
    const std::string e = parse_error(dir, text);
    EXPECT_NE(e.find(f + ":" + line + ":"), std::string::npos) << text << " -> " << e;
    EXPECT_NE(e.find(why), std::string::npos) << text << " -> " << e;
  };
  // A line with a field missing, and one with a field too many.
  expect(std::string(kRange) + "range2 0.2 2.0 0.01 -0.02 -0.01 105\n", "2", "range2 needs 8 fields");
  expect(std::string(kOdom) + "odom2diff 0.2 0.3 0.31 0 0.0785 0.0001 0.0001 0.0001 7\n", "2", "odom2diff needs 9 fields");
  // Not a number, NaN, Inf.
  expect(std::string(kRange) + "range2 0.2 2.0x 0.01 -0.02 -0.01 105 0\n", "2", "field 'range_m': '2.0x' is not a number");
  expect(std::string("\n") + kRange + "range2 0.2 nan 0.01 -0.02 -0.01 105 0\n", "3", "field 'range_m': 'nan' is not finite");
  expect(std::string(kOdom) + "odom2diff 0.2 inf 0.31 0 0.0785 0.0001 0.0001 0.0001\n", "2", "'v_left_mps': 'inf' is not finite");
  expect("point2 0.1 1 2 0 0 -nan 0\n", "1", "'c_yx': '-nan' is not finite");
  expect("range2 0.1 2.0 0.01 -0.02 -0.01 10.5 0\n", "1", "'anchor_id': '10.5' is not an integer");
  // Variances must be > 0.
  expect("range2 0.1 2.0 -0.01 -0.02 -0.01 105 0\n", "1", "'variance_m2': a variance must be > 0");
  expect("odom2diff 0.1 0.3 0.31 0 0.0785 0.0001 0 0.0001\n", "1", "'var_right': a variance must be > 0");
  expect("range2 0.1 -2.0 0.01 -0.02 -0.01 105 0\n", "1", "'range_m': a range must be >= 0");
  // Time going backwards, per type: a range after an odometry line of a later time is fine.
  expect(std::string(kRange) + "odom2diff 0.5 0.3 0.31 0 0.0785 0.0001 0.0001 0.0001\n" +
             "range2 0.2 2.0 0.01 -0.02 -0.01 105 0\nrange2 0.15 2.0 0.01 -0.02 -0.01 107 0\n",
         "4", "time 0.15 is before the previous range2 line's (0.2, line 3)");
  expect(std::string(kOdom) + kOdom, "2", "time 0.1 is equal to the previous odom2diff line's");
  // An unknown type.
  expect(std::string(kRange) + "range3 0.2 2.0 0.01 -0.02 -0.01 0 105 0\n", "2", "unknown measurement type 'range3'");
  // Wheelbases that disagree.
  expect(std::string(kOdom) + "odom2diff 0.2 0.3 0.31 0 0.08 0.0001 0.0001 0.0001\n", "2",
         "half track 0.08 differs from 0.0785 on line 1");
  expect("odom2diff 0.2 0.3 0.31 0 0 0.0001 0.0001 0.0001\n", "1", "the half track must be > 0");
  // Good lines with spaces at the end, tabs and CRLF read.
  EXPECT_EQ(parse_error(dir, "range2 0.1 2.0 0.01 -0.02 -0.01 105 0 \r\nodom2diff\t0.1 0 0 0 0.0785 1e-4 1e-4 1e-4\r\n\n"), "");
}

TEST(LibRsf, ABinaryFileIsRefusedWithoutEchoingItsBytes) {
  TempDir tmp;
  std::string bytes(200, '\0');
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>((i * 37 + 11) % 256);
  write_file(tmp.file("bin.txt"), bytes);
  const std::string msg = error_of<ParseError>([&] { read_librsf(tmp.file("bin.txt")); });
  EXPECT_NE(msg.find("bin.txt:1"), std::string::npos) << msg;
  for (char c : msg) EXPECT_TRUE(c >= 0x20 && c <= 0x7e) << "unprintable byte in: " << msg;
  EXPECT_LT(msg.size(), 200u + tmp.file("bin.txt").size());
}

TEST(LibRsf, TheTruthComesOnce) {
  TempDir dir;
  write_file(dir.file("in.txt"), std::string(kRange) + kOdom + "point2 0.1 1 2 0 0 0 0\n");
  write_file(dir.file("gt.txt"), "point2 0.1 1 2 0 0 0 0\n");
  RsfImportOptions opt;
  opt.truth = dir.file("gt.txt");
  std::string e = error_of<Error>([&] { import_librsf(dir.file("in.txt"), dir.file("a"), opt); });
  EXPECT_NE(e.find("give the ground truth once"), std::string::npos) << e;
  // A truth file with measurements in it.
  opt.truth = dir.file("in.txt");
  write_file(dir.file("in2.txt"), kRange);
  e = error_of<Error>([&] { import_librsf(dir.file("in2.txt"), dir.file("b"), opt); });
  EXPECT_NE(e.find("point2 lines only"), std::string::npos) << e;
  // The truth in the input itself.
  const RsfImport imp = import_librsf(dir.file("in.txt"), dir.file("c"));
  EXPECT_EQ(imp.dataset.groundtruth.size(), 1u);
  // Only a truth: nothing to import.
  e = error_of<Error>([&] { import_librsf(dir.file("gt.txt"), dir.file("d")); });
  EXPECT_NE(e.find("no range2 or odom2diff lines"), std::string::npos) << e;
}

// The imported recording fused with raw ranges and wheel speeds, no IMU. Neither accuracy nor
// start-up is asserted here (the filter's start-up is being reworked): only that the dataset is
// read as `fuse` reads it, that it is the sensor set asked for, and that fusing it either runs or
// stops with an Error that says why. What it did is printed.
TEST(LibRsf, TheImportedRecordingFusesWithRangesAndWheelSpeeds) {
  TempDir tmp;
  RsfImportOptions opt;
  opt.truth = kTruth;
  import_librsf(kInput, tmp.file("ds"), opt);
  write_file(tmp.file("uwb.yaml"),
             "ips: {mode: ranges}\n"
             "wheels:\n"
             "  input: speeds\n"
             "  config: [false, false, false, false, false, false, true, true, false, false, false, true, false, false, false]\n"
             "imu: {enabled: false}\n");
  const fusion::FusionConfig cfg = fusion::load_fusion_config(tmp.file("uwb.yaml"));
  const Dataset d = read_dataset(tmp.file("ds"), ranges_and_speeds(false));
  const fusion::SensorSet s = fusion::sensor_set(cfg, d);
  EXPECT_TRUE(s.ips_ranges);
  EXPECT_FALSE(s.ips_fixes);
  EXPECT_TRUE(s.wheels);
  EXPECT_FALSE(s.gyro);
  EXPECT_FALSE(s.accel);
  // One range per stamp: the start multilaterates a window of them (fusion/start_fix.hpp).
  const fusion::FusionRun run = fusion::run_fusion(d, cfg);
  EXPECT_NE(run.start.find("ranges to 4 anchors"), std::string::npos) << run.start;
  std::printf("fused %ld measurements into %zu poses\n", run.measurements, run.filtered.size());
  for (const auto& st : run.stats) {
    if (st.accepted + st.rejected_gate + st.rejected_other > 0) {
      std::printf("  %s: accepted %ld, gated %ld, other %ld\n", st.name.c_str(), st.accepted, st.rejected_gate,
                  st.rejected_other);
    }
  }
  EXPECT_FALSE(run.filtered.empty());
}

}  // namespace fusionmap
