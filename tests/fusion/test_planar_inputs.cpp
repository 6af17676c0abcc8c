// PlanarInputs (fusion/planar_inputs.hpp): a dataset's samples fed one at a time, in arrival
// order, give the measurements make_measurements gives over the whole dataset, the IMU's rest
// calibration and the accelerometer's lever-arm term included.
#include <gtest/gtest.h>

#include <cstdio>

#include "fusion/planar_inputs.hpp"
#include "fusion_test_util.hpp"

namespace fusionmap::fusion {
namespace {

/// The dataset with its wheels given as the body twist its encoder measurements are (what the
/// live node reads from nav_msgs/Odometry).
Dataset as_twist(Dataset d, FusionConfig& cfg) {
  d.body_twist = wheel_twists(d, cfg);
  d.wheels.clear();
  cfg.wheels.input = "twist";
  return d;
}

/// The samples in the order a live front end receives them: by arrival (receipt) time.
std::vector<Measurement> fed_live(const Dataset& d, const FusionConfig& cfg, double& held_max, PreprocessReport& rep) {
  struct Item {
    double t;
    int kind;
    std::size_t i;
  };
  std::vector<Item> items;
  for (std::size_t i = 0; i < d.ips.size(); ++i) items.push_back({d.ips[i].t, 0, i});
  for (std::size_t i = 0; i < d.body_twist.size(); ++i) items.push_back({d.body_twist[i].t, 1, i});
  for (std::size_t i = 0; i < d.imu.size(); ++i) items.push_back({d.imu[i].t, 2, i});
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.t < b.t; });
  PlanarInputs in(cfg, d.calibration);
  std::vector<Measurement> out;
  held_max = 0;
  for (const Item& it : items) {
    if (it.kind == 0) in.ips_fix(d.ips[it.i], out);
    if (it.kind == 1) in.body_twist(d.body_twist[it.i], out);
    if (it.kind == 2) in.imu(d.imu[it.i], out);
    // Nothing comes out older than held_from promised.
    const double from = in.held_from();
    if (std::isfinite(from)) held_max = std::max(held_max, it.t - from);
  }
  in.flush(out);
  rep = in.report();
  return out;
}

void expect_same_measurements(std::vector<Measurement> a, std::vector<Measurement> b, const char* what) {
  std::stable_sort(a.begin(), a.end(), process_before);
  std::stable_sort(b.begin(), b.end(), process_before);
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].sensor, b[i].sensor) << what << " " << i;
    ASSERT_EQ(a[i].seq, b[i].seq) << what << " " << i;
    ASSERT_EQ(a[i].t, b[i].t) << what << " " << i;
    ASSERT_EQ(a[i].z, b[i].z) << what << " " << i << " sensor " << a[i].sensor;
    ASSERT_EQ(a[i].R, b[i].R) << what << " " << i;
    ASSERT_EQ(a[i].lever, b[i].lever) << what << " " << i;
    ASSERT_EQ(a[i].loss, b[i].loss) << what << " " << i;
  }
}

TEST(PlanarInputs, OneSampleAtATimeTheyGiveWhatTheWholeDatasetGives) {
  const SimulationResult sim = simulate(test::builtin("paper_v030_w078"), 4);
  for (const double window : {0.0, 0.05}) {
    FusionConfig cfg = default_fusion_config();
    cfg.imu.angular_acceleration_window_s = window;  // 0.05: the accelerometer waits for later gyro samples.
    cfg.finalize();
    const Dataset d = as_twist(sim.dataset, cfg);
    PreprocessReport offline_rep, live_rep;
    const std::vector<Measurement> offline = make_measurements(d, cfg, offline_rep);
    double held = 0;
    const std::vector<Measurement> live = fed_live(d, cfg, held, live_rep);
    std::printf("lever-arm window %.2f s: %zu measurements; IMU calibration: offline '%s', live '%s'; held up to %.3f s\n",
                window, offline.size(), offline_rep.imu_calibration_note.c_str(), live_rep.imu_calibration_note.c_str(),
                held);
    ASSERT_TRUE(offline_rep.imu_calibrated);
    EXPECT_EQ(live_rep.imu_calibration_note, offline_rep.imu_calibration_note);
    EXPECT_EQ(live_rep.gyro_bias_base, offline_rep.gyro_bias_base);
    expect_same_measurements(offline, live, window > 0 ? "with the lever-arm term" : "without it");
    // The rest calibration holds the IMU about a second; afterwards only the lever-arm wait.
    EXPECT_LT(held, cfg.imu.calibrate_at_rest_s + 0.1);
  }
}

TEST(PlanarInputs, WithoutWheelMessagesTheRestCalibrationStillDecides) {
  const SimulationResult sim = simulate(test::builtin("paper_v015_w039"), 1);
  FusionConfig cfg = default_fusion_config();
  cfg.finalize();
  Dataset d = as_twist(sim.dataset, cfg);
  d.body_twist.clear();  // The base's odometry never comes.
  PreprocessReport rep;
  double held = 0;
  const std::vector<Measurement> live = fed_live(d, cfg, held, rep);
  std::printf("no wheels: %s; held up to %.2f s\n", rep.imu_calibration_note.c_str(), held);
  EXPECT_TRUE(rep.imu_calibrated);
  EXPECT_LT(held, cfg.imu.calibrate_at_rest_s + 2.5);
  EXPECT_FALSE(live.empty());
}

}  // namespace
}  // namespace fusionmap::fusion
