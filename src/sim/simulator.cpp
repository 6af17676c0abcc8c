#include "sim/simulator.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "core/angles.hpp"
#include "io/csv.hpp"
#include "sim/pose_helpers.hpp"

namespace fusionmap {

namespace {
const std::vector<std::string> kTruthColumns{"t_s", "t_emit_s", "x_m", "y_m", "z_m", "outlier_m", "beacons_used"};
}

SimulationResult simulate(const Scenario& sc, uint64_t seed) {
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  SimulationResult r;
  Dataset& d = r.dataset;
  d.calibration = sc.robot;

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
  IpsSimOutput ips = simulate_ips(sc.ips, d.calibration, gt, rng_ips);
  d.ips = std::move(ips.fixes);
  d.ips_ranges = std::move(ips.ranges);
  r.ips_truth = std::move(ips.truth);
  r.ips_emissions = ips.emissions;
  r.ips_dropped = ips.dropped;
  r.ips_invalid = ips.invalid;
  r.ips_outliers = ips.outliers;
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
    fmt::format_to(std::back_inserter(b), "{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.4f},{}\n", t.t, t.t_emit,
                   t.p_hedge_in_map.x(), t.p_hedge_in_map.y(), t.p_hedge_in_map.z(), t.outlier_m, t.beacons_used);
  }
  const std::filesystem::path p(dir);
  write_text_file((p / "ips_truth.csv").string(), fmt::to_string(b));
  write_text_file((p / "simulation.yaml").string(),
                  fmt::format("# How this dataset was made: fusionmap simulate --scenario {} --seed {}\n"
                              "scenario: {}\nseed: {}\nips_emissions: {}\nips_dropped: {}\nips_invalid: {}\n"
                              "ips_outliers: {}\n",
                              std::filesystem::path(scenario_path).stem().string(), seed,
                              std::filesystem::path(scenario_path).stem().string(), seed, r.ips_emissions,
                              r.ips_dropped, r.ips_invalid, r.ips_outliers));
}

std::vector<IpsTruth> read_ips_truth(const std::string& path) {
  CsvReader r(path, kTruthColumns);
  std::vector<IpsTruth> out;
  while (r.next()) {
    IpsTruth t;
    t.t = r.number(0);
    t.t_emit = r.number(1);
    t.p_hedge_in_map = {r.number(2), r.number(3), r.number(4)};
    t.outlier_m = r.number(5);
    t.beacons_used = static_cast<int>(r.integer(6));
    out.push_back(t);
  }
  return out;
}

}  // namespace fusionmap
