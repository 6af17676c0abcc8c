#include "sim/simulator.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "core/angles.hpp"
#include "sim/camera_sim.hpp"
#include "io/csv.hpp"
#include "sim/pose_helpers.hpp"

namespace fusionmap {

namespace {
std::string true_camera_yaml(const CameraIntrinsics& K, const Eigen::Isometry3d& T_base_camera) {
  return fmt::format("true_camera: {{T_base_camera: {}, fx: {:.6f}, fy: {:.6f}, cx: {:.6f}, cy: {:.6f}}}\n",
                     format_pose(T_base_camera), K.fx, K.fy, K.cx, K.cy);
}

const std::vector<std::string> kTruthColumns{"t_s", "t_emit_s", "host_delay_s", "x_m", "y_m", "z_m", "outlier_m", "beacons_used"};
}

SimulationResult simulate(const Scenario& sc, uint64_t seed) {
  const GroundTruth gt = scenario_ground_truth(sc, seed);
  SimulationResult r;
  r.start_yaw_offset_rad = start_yaw_offset(sc, seed);
  Dataset& d = r.dataset;
  d.calibration = sc.robot;
  d.calibration.encoder_counter_bits = sc.wheels.counter_bits;
  r.true_beacons = sc.robot.beacons;
  Rng rng_survey(seed, "survey");
  d.calibration.beacons = surveyed_beacons(sc.ips, r.true_beacons, rng_survey);
  r.true_camera = sc.robot.camera;
  r.true_T_base_camera = sc.robot.T_base_camera;
  Rng rng_camera(seed, "camera_calibration");
  apply_factory_calibration_errors(sc.camera, rng_camera, d.calibration.camera, d.calibration.T_base_camera);

  const double dt = 1.0 / sc.groundtruth_rate_hz;
  const int n = static_cast<int>(std::floor(sc.duration_s / dt + 1e-9)) + 1;
  d.groundtruth.reserve(n);
  d.groundtruth_twist.reserve(n);
  for (int k = 0; k < n; ++k) {
    const KinematicState s = gt.at(k * dt);
    StampedPose p;
    p.t = s.t;
    p.p = {s.x, s.y, 0.0};
    p.q = quat_from_yaw(wrap_angle(s.yaw));
    d.groundtruth.push_back(p);
    d.groundtruth_twist.push_back({s.t, s.v, 0.0, s.w, s.ax_body(), s.ay_body()});
  }

  Rng rng_ips(seed, "ips"), rng_wheels(seed, "wheels"), rng_imu(seed, "imu");
  IpsSimOutput ips = simulate_ips(sc.ips, d.calibration, r.true_beacons, gt, rng_ips);
  d.ips = std::move(ips.fixes);
  d.ips_ranges = std::move(ips.ranges);
  r.ips_truth = std::move(ips.truth);
  r.ips_emissions = ips.emissions;
  r.ips_dropped = ips.dropped;
  r.ips_invalid = ips.invalid;
  r.ips_outliers = ips.outliers;
  if (sc.ips.paired_heading) {
    // Its own stream, so that turning the second hedgehog on changes no other sensor's noise.
    Rng rng_heading(seed, "ips_heading");
    d.ips_heading = simulate_paired_heading(sc.ips, d.calibration, gt, d.ips, r.ips_truth, rng_heading);
  }
  d.wheels = simulate_wheels(sc.wheels, d.calibration, gt, rng_wheels);
  d.imu = simulate_imu(sc.imu, d.calibration, gt, rng_imu);
  return r;
}

void write_simulation(const std::string& dir, const SimulationResult& r, const std::string& scenario_path,
                      uint64_t seed) {
  write_dataset(dir, r.dataset);
  fmt::memory_buffer b;
  fmt::format_to(std::back_inserter(b), "{}\n", fmt::join(kTruthColumns, ","));
  for (const auto& t : r.ips_truth) {
    fmt::format_to(std::back_inserter(b), "{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.4f},{}\n", t.t, t.t_emit,
                   t.host_delay_s, t.p_hedge_in_map.x(), t.p_hedge_in_map.y(), t.p_hedge_in_map.z(), t.outlier_m,
                   t.beacons_used);
  }
  const std::filesystem::path p(dir);
  write_text_file((p / "ips_truth.csv").string(), fmt::to_string(b));
  std::string beacons;
  for (const Beacon& b : r.true_beacons) {
    beacons += fmt::format("  - {{address: {}, p_in_map: [{:.6f}, {:.6f}, {:.6f}]}}\n", b.address, b.p_in_map.x(),
                           b.p_in_map.y(), b.p_in_map.z());
  }
  const std::string name = std::filesystem::path(scenario_path).stem().string();
  write_text_file((p / "simulation.yaml").string(),
                  fmt::format("# How this dataset was made: fusionmap simulate --scenario {} --seed {}\n"
                              "scenario: {}\nseed: {}\nips_emissions: {}\nips_dropped: {}\nips_invalid: {}\n"
                              "ips_outliers: {}\n"
                              "# The robot's true start heading minus the scenario's (start_yaw_spread_deg).\n"
                              "start_yaw_offset_deg: {:.6f}\n"
                              "# Where the wall beacons really are; calibration.yaml has them as surveyed.\n"
                              "true_beacons:\n{}"
                              "# The camera the images were rendered with; calibration.yaml has the factory's.\n"
                              "{}",
                              name, seed, name, seed, r.ips_emissions, r.ips_dropped, r.ips_invalid, r.ips_outliers,
                              r.start_yaw_offset_rad * 180.0 / kPi, beacons, true_camera_yaml(r.true_camera, r.true_T_base_camera)));
}

std::vector<IpsTruth> read_ips_truth(const std::string& path) {
  CsvReader r(path, kTruthColumns);
  std::vector<IpsTruth> out;
  while (r.next()) {
    IpsTruth t;
    t.t = r.number(0);
    t.t_emit = r.number(1);
    t.host_delay_s = r.number(2);
    t.p_hedge_in_map = {r.number(3), r.number(4), r.number(5)};
    t.outlier_m = r.number(6);
    t.beacons_used = static_cast<int>(r.integer(7));
    out.push_back(t);
  }
  return out;
}

}  // namespace fusionmap
