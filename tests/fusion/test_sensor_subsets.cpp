// Any subset of the sensors: fusion without the IMU, without the IPS, with only wheels and raw
// IPS ranges (anchors given per row, UWB-style), and with the wheels given as speeds or as a body
// twist instead of ticks. Each run must work, say what it fused and what it only predicted, and
// reach the accuracy that subset allows (measured figures in the comments, bounds with margin).
#include <gtest/gtest.h>

#include <cstdio>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "fusion/sensor_set.hpp"
#include "fusion_test_util.hpp"
#include "test_util.hpp"

namespace fusionmap::fusion {

using namespace fusionmap::test;

namespace {

/// paper_v030_w078 with its start heading known (the runs without an IPS cannot find it).
Scenario scenario() {
  Scenario sc = builtin("paper_v030_w078");
  sc.start_yaw_spread_deg = 0.0;
  return sc;
}

double ate_mm(const SimulationResult& sim, const FusionRun& run, AlignMode mode = AlignMode::kNone) {
  return ate_of(sim.dataset.groundtruth, to_trajectory(run.filtered), mode).translation_m.mean * 1e3;
}

bool has(const std::vector<std::string>& v, const std::string& x) { return std::find(v.begin(), v.end(), x) != v.end(); }

/// The wheels as a motor controller reports them: each wheel's mean speed over every encoder
/// interval, stamped at the interval's end, with a variance for 2 ticks of error per interval.
std::vector<WheelSpeeds> speeds_from_ticks(const Dataset& d) {
  const double m_per_tick = 2.0 * kPi * d.calibration.wheel_radius_m / d.calibration.ticks_per_rev;
  std::vector<WheelSpeeds> out;
  for (std::size_t k = 1; k < d.wheels.size(); ++k) {
    const double dt = d.wheels[k].t - d.wheels[k - 1].t;
    const double var = std::pow(2.0 * m_per_tick / dt, 2);
    out.push_back({d.wheels[k].t, (d.wheels[k].left - d.wheels[k - 1].left) * m_per_tick / dt,
                   (d.wheels[k].right - d.wheels[k - 1].right) * m_per_tick / dt, var, var});
  }
  return out;
}

}  // namespace

TEST(SensorSubsets, WithoutTheImu) {
  const Scenario sc = scenario();
  const SimulationResult sim = simulate(sc, 1);
  FusionConfig all = default_fusion_config(), no_imu = default_fusion_config();
  no_imu.imu.enabled = false;
  no_imu.wheels.config[kRlVyaw] = true;  // The wheels' yaw rate takes the gyro's place.
  const FusionRun ra = run_fusion(sim.dataset, all), rn = run_fusion(sim.dataset, no_imu);
  std::printf("ATE all sensors %.1f mm, without the IMU %.1f mm\n", ate_mm(sim, ra), ate_mm(sim, rn));
  EXPECT_FALSE(rn.sensors.gyro);
  EXPECT_TRUE(has(rn.sensors.predicted_only, "ax"));
  EXPECT_TRUE(has(rn.sensors.predicted_only, "gyro_bias"));
  EXPECT_FALSE(has(rn.sensors.predicted_only, "vyaw"));
  EXPECT_TRUE(has(ra.sensors.measured, "gyro_bias"));
  EXPECT_EQ(rn.stats[kSensorGyro].accepted, 0);
  // Measured: 13.9 mm with every sensor, 11.3 mm without the IMU but with the wheels' yaw rate
  // (which the reference config does not fuse). Bound at 1.5x.
  EXPECT_LT(ate_mm(sim, rn), 17.0);
}

TEST(SensorSubsets, WithoutTheIpsTheFilterDeadReckonsFromTheStartPose) {
  Scenario sc = without_systematic_errors(scenario());
  sc.duration_s = 30.0;
  const SimulationResult sim = simulate(sc, 2);
  FusionConfig c = default_fusion_config();
  c.ips.enabled = false;
  c.initial_state.assign(PlanarState::kDim, 0.0);
  c.initial_state[PlanarState::kX] = sc.start.x();
  c.initial_state[PlanarState::kY] = sc.start.y();
  c.initial_state[PlanarState::kYaw] = sc.start.z();
  c.initial_estimate_covariance = {1e-6, 1e-6, 1e-6, 0.01, 0.01, 0.01, 0.1, 0.1, 1e-5, 1e-3};
  const FusionRun r = run_fusion(sim.dataset, c);
  const FusionRun with_ips = run_fusion(sim.dataset, default_fusion_config());
  EXPECT_FALSE(r.sensors.absolute_position());
  EXPECT_TRUE(has(r.sensors.predicted_only, "x"));
  EXPECT_TRUE(has(r.sensors.predicted_only, "yaw"));
  const std::vector<std::string> lines = describe(r.sensors);
  bool says = false;
  for (const auto& l : lines) says |= l.find("no IPS") != std::string::npos;
  EXPECT_TRUE(says);
  EXPECT_EQ(r.heading_hypotheses_left, 1);
  // Position uncertainty grows without bound, and so does the error; the first seconds stay close.
  const double std_start = std::sqrt(r.filtered[10].P(0, 0)), std_end = std::sqrt(r.filtered.back().P(0, 0));
  EXPECT_GT(std_end, 5.0 * std_start);
  const double ate = ate_mm(sim, r);
  std::printf("dead reckoning over 30 s: ATE %.1f mm (%.1f mm with the IPS), x std %.1f -> %.1f mm\n", ate,
              ate_mm(sim, with_ips), std_start * 1e3, std_end * 1e3);
  // Measured: 40.7 mm dead reckoning against 4.3 mm with the IPS; x std 3.9 -> 108.5 mm.
  EXPECT_GT(ate, 2.0 * ate_mm(sim, with_ips));
  EXPECT_LT(ate, 61.0);
}

TEST(SensorSubsets, OnlyWheelsAndRangesWithAnchorsPerRow) {
  const Scenario sc = scenario();
  const SimulationResult sim = simulate(sc, 3);
  FusionConfig c = default_fusion_config();
  c.imu.enabled = false;
  c.wheels.config[kRlVyaw] = true;
  c.ips.mode = "ranges";
  const FusionRun with_calibration = run_fusion(sim.dataset, c);

  // The same ranges as a UWB system gives them: each row with its anchor and variance, and no
  // beacons in calibration.yaml. The result must be the same, to the last bit.
  Dataset uwb = sim.dataset;
  std::map<int, Eigen::Vector3d> anchors;
  for (const Beacon& b : uwb.calibration.beacons) anchors[b.address] = b.p_in_map;
  for (IpsRange& r : uwb.ips_ranges) {
    r.anchor_in_map = anchors.at(r.beacon_address);
    r.variance_m2 = c.ips.range_noise_m * c.ips.range_noise_m;
  }
  uwb.calibration.beacons.clear();
  TempDir dir;
  write_dataset(dir.str(), uwb);
  const Dataset back = read_dataset(dir.str());
  ASSERT_TRUE(back.ips_ranges.front().anchor_in_map.has_value());
  const FusionRun per_row = run_fusion(back, c);
  std::printf("wheels + raw ranges only: ATE %.1f mm (calibration anchors), %.1f mm (anchors per row)\n",
              ate_mm(sim, with_calibration), ate_mm(sim, per_row));
  EXPECT_TRUE(per_row.sensors.ips_ranges);
  EXPECT_FALSE(per_row.sensors.ips_fixes);
  EXPECT_TRUE(has(per_row.sensors.predicted_only, "ax"));
  ASSERT_EQ(per_row.filtered.size(), with_calibration.filtered.size());
  // The file rounds the anchors to 0.1 mm: the same to well under a millimetre.
  for (std::size_t k = 0; k < per_row.filtered.size(); ++k) {
    ASSERT_NEAR(per_row.filtered[k].x[0], with_calibration.filtered[k].x[0], 2e-4) << k;
  }
  // Measured: 19.1 mm. Bound at 1.5x.
  EXPECT_LT(ate_mm(sim, per_row), 29.0);
}

TEST(SensorSubsets, WheelsAsSpeedsOrAsABodyTwist) {
  const Scenario sc = scenario();
  const SimulationResult sim = simulate(sc, 4);
  const FusionRun ticks = run_fusion(sim.dataset, default_fusion_config());

  Dataset d = sim.dataset;
  d.wheel_speeds = speeds_from_ticks(d);
  FusionConfig speeds = default_fusion_config();
  speeds.wheels.input = "speeds";
  const FusionRun rs = run_fusion(d, speeds);

  // A base's own odometry twist: the truth at 50 Hz with noise.
  Rng rng(4, "body_twist");
  for (std::size_t k = 0; k < sim.dataset.groundtruth_twist.size(); k += 2) {
    const BodyTwist& g = sim.dataset.groundtruth_twist[k];
    d.body_twist.push_back({g.t, g.vx + rng.normal(0, 0.01), g.vy + rng.normal(0, 0.005), g.wz + rng.normal(0, 0.02),
                            1e-4, 2.5e-5, 4e-4});
  }
  FusionConfig twist = default_fusion_config();
  twist.wheels.input = "twist";
  twist.wheels.config[kRlVyaw] = true;
  const FusionRun rt = run_fusion(d, twist);
  std::printf("wheels as ticks %.1f mm, as speeds %.1f mm, as a body twist %.1f mm\n", ate_mm(sim, ticks),
              ate_mm(sim, rs), ate_mm(sim, rt));
  EXPECT_GT(rs.stats[kSensorWheels].accepted, 1000);
  EXPECT_GT(rt.stats[kSensorWheels].accepted, 1000);
  EXPECT_TRUE(has(rs.sensors.used, "wheels (speeds)"));
  // Measured: 15.0 (ticks), 14.2 (speeds), 15.8 mm (twist).
  EXPECT_LT(ate_mm(sim, rs), 1.3 * ate_mm(sim, ticks));
  EXPECT_LT(ate_mm(sim, rt), 1.3 * ate_mm(sim, ticks));
}

// A motor controller that differences its encoders reports the mean speed over the interval
// before each stamp (speeds_from_ticks does the same): wheels.speeds_stamp end_of_interval fuses
// each row at its interval's midpoint. A row's lateral variance, when the file has the column,
// replaces wheels.vy_noise_mps.
TEST(SensorSubsets, WheelSpeedsOverTheIntervalBeforeTheirStampAndALateralVariance) {
  const SimulationResult sim = simulate(scenario(), 4);
  Dataset d = sim.dataset;
  d.wheel_speeds = speeds_from_ticks(d);
  FusionConfig instant = default_fusion_config();
  instant.wheels.input = "speeds";
  FusionConfig interval = instant;
  interval.wheels.speeds_stamp = "end_of_interval";
  instant.finalize();
  interval.finalize();
  PreprocessReport rep;
  const auto first_wheel = [](const std::vector<Measurement>& ms) {
    for (const Measurement& m : ms)
      if (m.sensor == kSensorWheels) return m;
    return Measurement{};
  };
  const double t1 = d.wheel_speeds[1].t, t0 = d.wheel_speeds[0].t;
  const Measurement mi = first_wheel(make_measurements(d, instant, rep));
  std::vector<Measurement> ms = make_measurements(d, interval, rep);
  const Measurement mv = first_wheel(ms);
  EXPECT_DOUBLE_EQ(mi.t, t0);
  EXPECT_NEAR(mv.t, t0 - 0.5 * (t1 - t0), 1e-12) << "the first row's interval is taken as long as the second's";
  int seen = 0;
  for (const Measurement& m : ms) {
    if (m.sensor != kSensorWheels || m.seq != 1) continue;
    EXPECT_NEAR(m.t, 0.5 * (t0 + t1), 1e-12);
    ++seen;
  }
  EXPECT_EQ(seen, 1);
  const double a_instant = ate_mm(sim, run_fusion(d, instant)), a_interval = ate_mm(sim, run_fusion(d, interval));
  std::printf("speeds stamped as instants %.2f mm, over the interval before the stamp %.2f mm\n", a_instant, a_interval);
  EXPECT_LT(a_interval, a_instant);  // Measured: 14.24 and 14.15 mm (at 50 Hz the shift is 10 ms).

  ASSERT_TRUE(instant.wheels.config[kRlVy]);
  for (WheelSpeeds& w : d.wheel_speeds) w.lateral_var = 4e-4;
  for (const Measurement& m : make_measurements(d, instant, rep)) {
    if (m.sensor != kSensorWheels) continue;
    for (int j = 0; j < static_cast<int>(m.z.size()); ++j)
      if (m.index[j] == PlanarState::kVy) {
        ASSERT_DOUBLE_EQ(m.R(j, j), 4e-4);
      }
  }
}

// The config's T_base_sensor keys override calibration.yaml: a dataset whose calibration has the
// IMU and the hedgehog in the wrong place, fused with the right mounting in the config, gives
// the original run exactly; without the keys it is worse.
TEST(SensorSubsets, ConfigMountingOverridesCalibration) {
  const SimulationResult sim = simulate(scenario(), 6);
  const FusionRun right = run_fusion(sim.dataset, default_fusion_config());
  Dataset wrong = sim.dataset;
  wrong.calibration.T_base_imu.linear() = R_body_optical() * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  wrong.calibration.p_hedge_in_base = {0.2, 0.1, 0.3};
  FusionConfig keys = default_fusion_config();
  keys.imu.T_base_sensor = sim.dataset.calibration.T_base_imu;
  Eigen::Isometry3d hedge = Eigen::Isometry3d::Identity();
  hedge.translation() = sim.dataset.calibration.p_hedge_in_base;
  keys.ips.T_base_sensor = hedge;
  const FusionRun fixed = run_fusion(wrong, keys), off = run_fusion(wrong, default_fusion_config());
  std::printf("ATE %.2f mm right calibration, %.2f mm wrong calibration with the config's mounting, %.2f mm without\n",
              ate_mm(sim, right), ate_mm(sim, fixed), ate_mm(sim, off));
  ASSERT_EQ(fixed.filtered.size(), right.filtered.size());
  for (std::size_t k = 0; k < right.filtered.size(); ++k) ASSERT_NEAR(fixed.filtered[k].x[0], right.filtered[k].x[0], 1e-9);
  EXPECT_NE(fixed.preprocess.mounts[1].find("the config's T_base_sensor"), std::string::npos) << fixed.preprocess.mounts[1];
  EXPECT_NE(off.preprocess.mounts[1].find("calibration.yaml"), std::string::npos);
  EXPECT_GT(ate_mm(sim, off), 1.2 * ate_mm(sim, right));
  FusionConfig bad = default_fusion_config();
  bad.wheels.T_base_sensor = hedge;
  EXPECT_THROW(bad.finalize(), ConfigError);
}

TEST(SensorSubsets, AMissingSensorFileSaysHowToGoOnWithoutIt) {
  const SimulationResult sim = simulate(scenario(), 5);
  TempDir dir;
  write_dataset(dir.str(), sim.dataset);
  std::filesystem::remove(dir.file("imu.csv"));
  DatasetReadOptions o;
  o.missing_hint = [](const std::string& s) { return "set " + s + ".enabled: false"; };
  const std::string e = error_of<Error>([&] { read_dataset(dir.str(), o); });
  EXPECT_NE(e.find("imu.csv: file not found; set imu.enabled: false"), std::string::npos) << e;
  o.imu = false;
  EXPECT_TRUE(read_dataset(dir.str(), o).imu.empty());
  o.wheel_input = WheelInput::kSpeeds;
  EXPECT_NE(error_of<Error>([&] { read_dataset(dir.str(), o); }).find("wheel_speeds.csv: file not found"), std::string::npos);
}

}  // namespace fusionmap::fusion
