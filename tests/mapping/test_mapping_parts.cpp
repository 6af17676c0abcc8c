// The mapper's parts, each on its own: node selection by rate and motion, odometry interpolation
// and its refusals, the voxel filter, the neighbour index, PLY round trips and the config.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "io/csv.hpp"
#include "mapping/mapper_options.hpp"
#include "mapping/node_selector.hpp"
#include "mapping/odometry_source.hpp"
#include "mapping/ply.hpp"
#include "mapping/point_cloud.hpp"
#include "mapping/vocabulary.hpp"
#include "test_util.hpp"

namespace fusionmap::mapping {
namespace {

Eigen::Isometry3d pose(double x, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation().x() = x;
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

/// Frames at 30 Hz over 10 s with the given motion; returns the stamps of the nodes made.
template <typename Motion>
std::vector<double> nodes_made(double rate_hz, const NodeOptions& opt, Motion motion) {
  NodeSelector s(rate_hz, opt);
  std::vector<double> made;
  for (int k = 0; k <= 300; ++k) {
    const double t = k / 30.0;
    const Eigen::Isometry3d T = motion(t);
    const FrameDecision d = s.decide(t, T);
    if (d == FrameDecision::kTooSoon) continue;
    s.looked_at(t);
    if (d == FrameDecision::kNode) {
      s.made_node(t, T);
      made.push_back(t);
    }
  }
  return made;
}

// What the update thresholds do at 10 Hz (docs/mapping.md): turning in place at 0.2 rad/s, the
// robot turns exactly the 0.1 rad threshold in 0.5 s, so rounding decides between that frame
// and the next: a node every 0.5 or 0.6 s (about 1.8 Hz), whatever the detection rate above
// that. At 0.21 rad/s it is every 0.5 s. Driving at 0.3 m/s, the 0.1 m threshold lets a node through every 0.4 s
// (the first 10 Hz frame past 0.33 s).
TEST(NodeSelector, TheUpdateThresholdsNotTheRateDecideHowOftenAMovingRobotMakesNodes) {
  const NodeOptions defaults;
  const auto turning = [](double t) { return pose(0.0, 0.2 * t); };
  const auto turning_faster = [](double t) { return pose(0.0, 0.21 * t); };
  const auto driving = [](double t) { return pose(0.3 * t, 0.0); };
  const std::vector<double> turn10 = nodes_made(10.0, defaults, turning), turn1 = nodes_made(1.0, defaults, turning);
  for (std::size_t i = 1; i < turn10.size(); ++i) {
    const double gap = turn10[i] - turn10[i - 1];
    EXPECT_TRUE(std::abs(gap - 0.5) < 1e-9 || std::abs(gap - 0.6) < 1e-9) << gap;
  }
  EXPECT_EQ(turn10.size(), 18u);
  const std::vector<double> faster = nodes_made(10.0, defaults, turning_faster);
  EXPECT_EQ(faster.size(), 21u);  // 0, 0.5, ..., 10 s.
  EXPECT_NEAR(faster[1] - faster[0], 0.5, 1e-9);
  EXPECT_EQ(turn1.size(), 11u);  // At 1 Hz every frame looked at has turned 0.2 rad.
  const std::vector<double> drive10 = nodes_made(10.0, defaults, driving);
  EXPECT_NEAR(drive10[1] - drive10[0], 0.4, 1e-9);
  EXPECT_EQ(drive10.size(), 26u);
  NodeOptions every;
  every.linear_update_m = every.angular_update_rad = 0.0;
  EXPECT_EQ(nodes_made(10.0, every, turning).size(), 101u);
  // Standing still, only the first frame makes a node.
  EXPECT_EQ(nodes_made(10.0, defaults, [](double) { return pose(1.0, 0.3); }).size(), 1u);
}

TEST(OdometrySource, InterpolatesAndRefusesWhatIsNotThere) {
  Trajectory tr;
  for (int k = 0; k <= 10; ++k) {
    StampedPose p;
    p.t = 0.1 * k;
    p.p = {0.3 * p.t, 0.0, 0.0};
    p.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * p.t, Eigen::Vector3d::UnitZ()));
    tr.push_back(p);
  }
  const OdometrySource odom(tr, "odom.tum");
  EXPECT_NEAR(odom.measured_rate_hz(), 10.0, 1e-9);
  const auto T = odom.pose_at(0.45, 0.2);
  ASSERT_TRUE(T.has_value());
  EXPECT_NEAR(T->translation().x(), 0.135, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(T->linear()).angle(), 0.09, 1e-12);
  EXPECT_FALSE(odom.pose_at(1.5, 0.2).has_value());   // After the end.
  EXPECT_TRUE(odom.pose_at(1.1, 0.2).has_value());    // Within the gap of the last pose.
  Trajectory gappy = tr;
  gappy.erase(gappy.begin() + 3, gappy.begin() + 8);  // 0.2 .. 0.8 s.
  EXPECT_FALSE(OdometrySource(gappy, "gappy.tum").pose_at(0.5, 0.2).has_value());
  // Backwards odometry is an error naming the file and the pose.
  Trajectory back = tr;
  std::swap(back[4], back[5]);
  try {
    OdometrySource bad(back, "back.tum");
    FAIL() << "accepted odometry that goes backwards";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("back.tum: odometry pose 6"), std::string::npos) << e.what();
  }
}

// The relative-motion covariance rows of fuse's CSV, chained over a span: a robot driving
// straight along x at 1 m/s, each 0.1 s row with its own motion covariance. Over whole rows the
// covariances add, the lateral one growing with the heading's (the lever of the distance still
// to go); a part of a row takes that fraction of it; a row without one (rel_ok 0) ends the chain.
TEST(OdometrySource, ChainsTheRelativeMotionCovarianceOverASpan) {
  Trajectory tr;
  for (int k = 0; k <= 4; ++k) {
    StampedPose p;
    p.t = 0.1 * k;
    p.p = {0.1 * k, 0.0, 0.0};
    tr.push_back(p);
  }
  test::TempDir dir;
  std::string csv = "t_s,std_x_m,std_y_m,std_yaw_rad,cov_x_y_m2,rel_ok,rel_cov_x_x_m2,rel_cov_x_y_m2,rel_cov_x_yaw_mrad,"
                    "rel_cov_y_y_m2,rel_cov_y_yaw_mrad,rel_cov_yaw_yaw_rad2\n";
  csv += "0.0,0.01,0.01,0.1,0,0,0,0,0,0,0,0\n";
  for (int k = 1; k <= 3; ++k) csv += fmt::format("{:.1f},0.01,0.01,0.1,0,1,1e-6,0,0,1e-6,0,1e-4\n", 0.1 * k);
  csv += "0.4,0.01,0.01,0.1,0,0,0,0,0,0,0,0\n";
  write_text_file(dir.file("odom.csv"), csv);
  OdometrySource odom(tr, "odom.tum");
  odom.set_covariances(read_odometry_covariance(dir.file("odom.csv"), true));
  ASSERT_TRUE(odom.has_relative_covariance());
  const auto two = odom.relative_covariance(0.0, 0.2);
  ASSERT_TRUE(two.has_value());
  // Row 1 then row 2 (0.1 m on): x 1e-6 + 1e-6; yaw 2e-4; y 1e-6 + (1e-6 + 0.1^2 x 1e-4); y-yaw 0.1 x 1e-4.
  EXPECT_NEAR((*two)(0, 0), 2e-6, 1e-15);
  EXPECT_NEAR((*two)(2, 2), 2e-4, 1e-15);
  EXPECT_NEAR((*two)(1, 1), 3e-6, 1e-15);
  EXPECT_NEAR((*two)(1, 2), 1e-5, 1e-15);
  const auto half = odom.relative_covariance(0.1, 0.15);
  ASSERT_TRUE(half.has_value());
  EXPECT_NEAR((*half)(0, 0), 0.5e-6, 1e-15);
  EXPECT_FALSE(odom.relative_covariance(0.25, 0.4).has_value());  // Row 4 has none.
  // A negative variance is an error naming the file and line.
  write_text_file(dir.file("bad.csv"), csv.substr(0, csv.find("0.2,")) + "0.2,0.01,0.01,0.1,0,1,-1e-6,0,0,1e-6,0,1e-4\n");
  try {
    read_odometry_covariance(dir.file("bad.csv"), true);
    FAIL() << "accepted a negative variance";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv: line 4: a relative-motion variance is negative"), std::string::npos)
        << e.what();
  }
}

TEST(PointCloud, VoxelFilterKeepsOneCentroidPerVoxelAndNeighboursMatchBruteForce) {
  Rng rng(5, "cloud");
  Cloud c;
  for (int i = 0; i < 4000; ++i) {
    c.push_back({Eigen::Vector3f(rng.uniform(0, 0.5), rng.uniform(0, 0.5), rng.uniform(0, 0.2)), 10, 20, 30});
  }
  const Cloud v = voxel_filter(c, 0.1);
  EXPECT_EQ(v.size(), 5u * 5u * 2u);
  EXPECT_EQ(v[0].g, 20);
  EXPECT_EQ(voxel_filter(c, 0.0).size(), c.size());
  const NeighbourIndex index(c, 0.05);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3f q(rng.uniform(-0.1, 0.6), rng.uniform(-0.1, 0.6), rng.uniform(-0.1, 0.3));
    double best = 1e9;
    for (const auto& p : c) best = std::min(best, static_cast<double>((p.p - q).norm()));
    const double got = index.nearest(q);
    if (best <= 0.05) EXPECT_NEAR(got, best, 1e-6);
    else EXPECT_LT(got, 0.0);
  }
}

TEST(Ply, RoundTripsAndRefusesATruncatedFile) {
  test::TempDir dir;
  Cloud c{{Eigen::Vector3f(1, 2, 3), 255, 0, 7}, {Eigen::Vector3f(-1.5f, 0.25f, 9), 1, 2, 3}};
  write_ply(dir.file("c.ply"), c);
  const Cloud back = read_ply(dir.file("c.ply"));
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].p, c[1].p);
  EXPECT_EQ(back[0].r, 255);
  EXPECT_EQ(back[0].b, 7);
  std::string bytes = test::read_file(dir.file("c.ply"));
  test::write_file(dir.file("cut.ply"), bytes.substr(0, bytes.size() - 5));
  EXPECT_THROW(read_ply(dir.file("cut.ply")), Error);
}

TEST(MapperOptions, ReferenceConfigHoldsTheDefaultsAndUnknownKeysAreErrors) {
  const MapperOptions ref = load_mapper_options(std::string(FUSIONMAP_SOURCE_DIR) + "/config/mapper.yaml");
  const MapperOptions def;
  EXPECT_EQ(ref.nodes.linear_update_m, def.nodes.linear_update_m);
  EXPECT_EQ(ref.nodes.angular_update_rad, def.nodes.angular_update_rad);
  EXPECT_EQ(ref.cloud.decimation, def.cloud.decimation);
  EXPECT_EQ(ref.cloud.voxel_size_m, def.cloud.voxel_size_m);
  EXPECT_EQ(ref.grid.cell_size_m, def.grid.cell_size_m);
  EXPECT_EQ(ref.database.synchronous, def.database.synchronous);
  test::TempDir dir;
  test::write_file(dir.file("m.yaml"), "mapper:\n  nodes: {linear_update: 0.2}\n");
  try {
    load_mapper_options(dir.file("m.yaml"));
    FAIL() << "accepted an unknown key";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("linear_update"), std::string::npos) << e.what();
  }
  test::write_file(dir.file("n.yaml"), "mapper:\n  cloud: {decimation: 0}\n");
  EXPECT_THROW(load_mapper_options(dir.file("n.yaml")), ConfigError);
  test::write_file(dir.file("s.yaml"), "mapper:\n  database: {synchronous: off}\n");
  const std::string bad_sync = test::error_of<ConfigError>([&] { load_mapper_options(dir.file("s.yaml")); });
  EXPECT_NE(bad_sync.find("database.synchronous"), std::string::npos) << bad_sync;
  test::write_file(dir.file("t.yaml"), "mapper:\n  database: {synchronous: normal}\n");
  EXPECT_EQ(load_mapper_options(dir.file("t.yaml")).database.synchronous, "normal");
}

// What a map database stores of its session's options reads back to the same values: every key,
// set away from its default.
TEST(MapperOptions, TheWrittenYamlReadsBackToTheSameOptions) {
  MapperOptions o;
  o.nodes.detection_rate_hz = 7.25;
  o.nodes.linear_update_m = 0.0123456789012345;
  o.nodes.angular_update_rad = 1e-7;
  o.nodes.max_pose_gap_s = 0.3;
  o.nodes.max_heading_std_rad = 0.05;
  o.cloud.decimation = 3;
  o.cloud.min_depth_m = 0.2;
  o.cloud.max_depth_m = 3.7;
  o.cloud.voxel_size_m = 0.015;
  o.grid.cell_size_m = 0.07;
  o.grid.max_range_m = 3.3;
  o.grid.ground_max_height_m = 0.04;
  o.grid.obstacle_max_height_m = 1.9;
  o.grid.hit_log_odds = 0.9;
  o.grid.miss_log_odds = -0.3;
  o.grid.clamp_log_odds = 4.5;
  o.graph.stm_seconds = 4.0;
  o.graph.proximity_radius_m = 0.6;
  o.graph.proximity_max_angle_rad = 0.7;
  o.graph.max_candidates = 3;
  o.graph.loop_min_score = 0.11;
  o.graph.min_inliers = 17;
  o.graph.loop_sigma_m = 0.03;
  o.graph.loop_sigma_rad = 0.025;
  o.graph.odometry_sigma_floor_m = 0.002;
  o.graph.odometry_sigma_per_m = 0.015;
  o.graph.odometry_sigma_floor_rad = 0.003;
  o.graph.odometry_sigma_per_rad = 0.02;
  o.graph.max_error_sigmas = 4.5;
  o.graph.absolute_priors = !MapperOptions{}.graph.absolute_priors;
  o.memory.time_threshold_ms = 12.5;
  o.memory.max_working_memory = 77;
  o.memory.transfer_batch = 2;
  o.memory.max_retrieved = 9;
  o.database.synchronous = "normal";
  const std::string text = mapper_options_yaml(o);
  const MapperOptions back = mapper_options_from_yaml(text, "written");
  EXPECT_EQ(mapper_options_yaml(back), text);
  EXPECT_EQ(back.nodes.linear_update_m, o.nodes.linear_update_m);
  EXPECT_EQ(back.nodes.angular_update_rad, o.nodes.angular_update_rad);
  EXPECT_EQ(back.graph.absolute_priors, o.graph.absolute_priors);
  EXPECT_EQ(back.memory.max_working_memory, 77);
  EXPECT_EQ(back.database.synchronous, "normal");
  // Every key of the reference config is written (and nothing else): the two list the same keys.
  const MapperOptions ref = load_mapper_options(std::string(FUSIONMAP_SOURCE_DIR) + "/config/mapper.yaml");
  EXPECT_EQ(mapper_options_yaml(mapper_options_from_yaml(mapper_options_yaml(ref), "ref")), mapper_options_yaml(ref));
  EXPECT_NE(text.find("max_retrieved: 9"), std::string::npos) << text;
}

}  // namespace
}  // namespace fusionmap::mapping

namespace fusionmap::mapping {
namespace {

cv::Mat random_descriptors(int rows, uint64_t seed) {
  Rng rng(seed, "descriptors");
  cv::Mat d(rows, 32, CV_8U);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < 32; ++c) d.at<uchar>(r, c) = static_cast<uchar>(rng.uniform() * 256) & 0xFF;
  }
  return d;
}

// The vocabulary's working-memory index: a node removed (to long-term memory) is no longer a
// hypothesis and comes back as it was; a vocabulary restored from its stored words quantises
// as the original does.
TEST(Vocabulary, NodesLeaveAndComeBackAndAStoredVocabularyQuantisesTheSame) {
  Vocabulary v;
  const cv::Mat a = random_descriptors(300, 1), b = random_descriptors(300, 2);
  const std::vector<int> wa = v.quantise(a);
  v.add_node(0, wa);
  const std::vector<int> wb = v.quantise(b);
  v.add_node(1, wb);
  EXPECT_EQ(v.nodes(), 2);
  const LoopHypothesis h = v.best_match(v.quantise(a), 2);
  EXPECT_EQ(h.node, 0);
  EXPECT_NEAR(h.score, 1.0, 1e-9);
  v.remove_node(0, wa);
  EXPECT_EQ(v.nodes(), 1);
  EXPECT_NE(v.best_match(v.quantise(a), 2).node, 0);
  v.add_node(0, wa);
  EXPECT_EQ(v.best_match(v.quantise(a), 2).node, 0);
  // Restored from the descriptors of its words, in order: the same words for new descriptors.
  Vocabulary restored;
  restored.restore_words(v.descriptors_from(0));
  EXPECT_EQ(restored.words(), v.words());
  const cv::Mat c = random_descriptors(200, 3);
  EXPECT_EQ(restored.quantise(c), v.quantise(c));
}

}  // namespace
}  // namespace fusionmap::mapping
