#pragma once
// Runs a scenario: ground truth, then each sensor with its own random stream derived from the
// seed. The same scenario and seed give byte-identical files.
#include <cstdint>
#include <string>

#include "io/dataset.hpp"
#include "sim/ips_sim.hpp"
#include "sim/scenario.hpp"

namespace fusionmap {

struct SimulationResult {
  Dataset dataset;
  std::vector<IpsTruth> ips_truth;
  int ips_emissions = 0;   ///< IPS emissions in the run.
  int ips_dropped = 0;     ///< Emissions with no fix (dropouts, outages).
  int ips_invalid = 0;     ///< Fix rows flagged invalid.
  int ips_outliers = 0;    ///< Valid fixes with multipath on one range.
  std::vector<Beacon> true_beacons;  ///< Where the wall beacons really are (the dataset has the surveyed ones).
  double start_yaw_offset_rad = 0.0;  ///< The seed's start-heading offset (start_yaw_spread_deg).
  CameraIntrinsics true_camera;       ///< The intrinsics images are rendered with (the dataset has the factory's).
  Eigen::Isometry3d true_T_base_camera = Eigen::Isometry3d::Identity();  ///< The true camera extrinsic.
};

SimulationResult simulate(const Scenario& scenario, uint64_t seed);

/// Writes the dataset plus ips_truth.csv and scenario.yaml (the scenario file's path and seed).
void write_simulation(const std::string& dir, const SimulationResult& r, const std::string& scenario_path,
                      uint64_t seed);

std::vector<IpsTruth> read_ips_truth(const std::string& path);

}  // namespace fusionmap
