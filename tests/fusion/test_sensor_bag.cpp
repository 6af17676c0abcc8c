// A simulated run of the paper robot written as its drivers' bag (io/sensor_bag.hpp): the streams
// must come back as written (counts, the wheels' twist against the true one, the IMU's
// accelerometer interpolated to the gyro's stamps), and the node's filter on that bag, with the
// paper robot's parameters, must give a continuous odom -> base_link and a map -> base_link that
// follows the true path (REP-105, fusion/rep105.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "eval/metrics.hpp"
#include "fusion/rep105.hpp"
#include "fusion/rl_params.hpp"
#include "fusion/wheel_odometry.hpp"
#include "fusion_test_util.hpp"
#include "io/ros_msgs.hpp"
#include "io/sensor_bag.hpp"
#include "test_util.hpp"

namespace fusionmap::fusion {

namespace {

struct SensorBagRun {
  SimulationResult sim;
  Dataset dataset;  ///< As read back from the files the bag was written from.
  Bag bag;
};

SensorBagRun sensor_bag(uint64_t seed, double duration) {
  Scenario sc = test::builtin("paper_v030_w078");
  sc.duration_s = duration;
  SensorBagRun r;
  r.sim = simulate(sc, seed);
  test::TempDir dir;
  write_dataset(dir.file("sim"), r.sim.dataset);
  write_sensor_bag(dir.file("sim"), dir.file("sensors.bag"));
  r.dataset = read_dataset(dir.file("sim"));
  r.bag = read_bag(dir.file("sensors.bag"));
  return r;
}

}  // namespace

TEST(SensorBag, TheStreamsComeBackAsWritten) {
  const SensorBagRun r = sensor_bag(1, 20.0);
  const Dataset& d = r.dataset;
  const auto odom = r.bag.on_topic("/odom"), imu = r.bag.on_topic("/imu/data"), ips = r.bag.on_topic("/hedge_pos_a");
  EXPECT_EQ(odom.size(), d.wheels.size() - 1);
  EXPECT_EQ(ips.size(), d.ips.size());
  const long gyro = std::count_if(d.imu.begin(), d.imu.end(), [](const ImuSample& s) { return s.kind == ImuKind::kGyro; });
  EXPECT_GE(static_cast<long>(imu.size()), gyro - 2) << "every gyro sample inside the accelerometer's span";
  EXPECT_LE(static_cast<long>(imu.size()), gyro);
  // The wheels' twist against the true body speed at the same stamps (the simulated wheels slip,
  // and their radii and stamps are off), and their pose against encoder dead reckoning.
  double sq = 0;
  std::size_t j = 0;
  const auto& truth = d.groundtruth_twist;
  for (const BagMessage* m : odom) {
    const ros::Odometry o = ros::decode_odometry(m->data);
    while (j + 1 < truth.size() && truth[j + 1].t <= o.header.stamp) ++j;
    sq += std::pow(o.linear.x() - truth[j].vx, 2);
  }
  const double rms_vx = std::sqrt(sq / static_cast<double>(odom.size()));
  std::printf("wheel odometry: rms |vx - vx_true| %.4f m/s over %zu messages\n", rms_vx, odom.size());
  EXPECT_LT(rms_vx, 0.03);
  const Trajectory dr = wheel_dead_reckoning(d.wheels, d.calibration, Eigen::Vector3d::Zero());
  const ros::Odometry last = ros::decode_odometry(odom.back()->data);
  EXPECT_NEAR((last.position - dr.back().p).norm(), 0.0, 1e-9);
  // The accelerometer at a gyro stamp lies between its two neighbouring samples.
  const ros::Imu m = ros::decode_imu(imu[imu.size() / 2]->data);
  const ImuSample *before = nullptr, *after = nullptr;
  for (const ImuSample& s : d.imu) {
    if (s.kind != ImuKind::kAccel) continue;
    if (s.t <= m.header.stamp) before = &s;
    if (s.t > m.header.stamp && !after) after = &s;
  }
  ASSERT_TRUE(before && after);
  for (int a = 0; a < 3; ++a) {
    EXPECT_GE(m.linear_acceleration[a], std::min(before->v[a], after->v[a]) - 1e-12);
    EXPECT_LE(m.linear_acceleration[a], std::max(before->v[a], after->v[a]) + 1e-12);
  }
  EXPECT_EQ(m.orientation_covariance(0, 0), -1.0) << "no orientation";
  const ros::HedgePos h = ros::decode_hedge_pos(ips.front()->data, false);
  EXPECT_EQ(h.x_m, d.ips.front().p_hedge_in_map.x());
  EXPECT_EQ(ips.front()->t_record, d.ips.front().t);
  EXPECT_EQ(r.bag.connections.at(3).md5sum, "674512ab330b329e8180ed5adabac64b") << "genmsg's md5 of hedge_pos_a";
}

TEST(SensorBag, ThePaperNodeParametersGiveRep105FramesOnIt) {
  const SensorBagRun r = sensor_bag(2, 40.0);
  const RlParams p = read_rl_params_file(builtin_config_path("fusionmap_node_paper.yaml"));
  const Rep105Run run = fuse_bag_rep105(r.bag, p.fusion);
  EXPECT_TRUE(run.local.health.ok());
  EXPECT_TRUE(run.global.health.ok());
  const AteResult global = test::ate_of(r.sim.dataset.groundtruth, run.global.filtered);
  // After the start: the 3D filter has no heading hypotheses and turns onto the path's heading
  // over the first seconds, from the fixes alone.
  Trajectory settled;
  for (const auto& q : run.global.filtered)
    if (q.t > 10.0) settled.push_back(q);
  const AteResult after = test::ate_of(r.sim.dataset.groundtruth, settled);
  const StepStats global_steps = largest_step(settled);
  std::printf("paper node parameters on the sensor bag: map -> base_link ATE rmse %.3f m (after 10 s %.3f m); "
              "largest change of step between 10 Hz outputs: odom -> base_link %.4f m, map -> base_link after 10 s "
              "%.4f m\n",
              global.translation_m.rmse, after.translation_m.rmse, run.odom_steps.largest_jump_m,
              global_steps.largest_jump_m);
  EXPECT_LT(after.translation_m.rmse, 0.10);
  // Motion alone: at 10 Hz, 0.5 m/s^2 moves a step by 5 mm; the fixes move the map estimate more.
  EXPECT_LT(run.odom_steps.largest_jump_m, 0.01);
  EXPECT_LT(run.odom_steps.largest_jump_m, 0.5 * global_steps.largest_jump_m);
}

}  // namespace fusionmap::fusion
