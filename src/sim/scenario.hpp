#pragma once
// A simulation scenario: the robot's path and every sensor's settings, loaded from a YAML file
// under scenarios/ (see scenarios/README.md for the keys). Defaults live in the option structs.
#include <string>
#include <vector>

#include "io/calibration.hpp"
#include "sim/camera_sim.hpp"
#include "sim/imu_sim.hpp"
#include "sim/ips_sim.hpp"
#include "sim/trajectory.hpp"
#include "sim/wheel_sim.hpp"
#include "sim/world.hpp"

namespace fusionmap {

struct Scenario {
  std::string name;                 ///< Short name (the file name without .yaml).
  std::string description;          ///< One line on what the scenario is for.
  double duration_s = 60.0;         ///< Length of the run, s.
  Eigen::Vector3d start{3.0, 1.5, 0.0};  ///< Start pose (x m, y m, yaw rad) of base_link in map.
  /// The robot's heading at start is unknown to the filter: each seed starts it at start yaw + d,
  /// d uniform in [-spread, spread], and it first turns in place by -d (after a 1 s rest) onto the
  /// path's heading, so the path stays in the room. 0 = start exactly at the start yaw. Degrees.
  double start_yaw_spread_deg = 0.0;
  double groundtruth_rate_hz = 100.0;    ///< Rate of groundtruth.txt and groundtruth_twist.csv, Hz.
  MotionLimits limits;
  std::vector<PathSegment> path;    ///< Repeated until duration_s is covered.
  WorldOptions world;
  Calibration robot;                ///< Nominal robot geometry and sensor extrinsics (beacons come from world).
  IpsSimOptions ips;
  WheelSimOptions wheels;
  ImuSimOptions imu;
  CameraSimOptions camera;

  void validate(const std::string& where) const;
};

/// The robot as the paper describes it, with the D435i at the front (defaults for every scenario).
Calibration default_robot();

Scenario load_scenario(const std::string& path);

/// The start-heading offset d of this seed (0 without start_yaw_spread_deg), rad.
double start_yaw_offset(const Scenario& sc, uint64_t seed);
/// The seed's ground truth: the start heading offset by start_yaw_offset, a 1 s rest and the turn
/// back onto the path's heading run once, then the path repeated (see start_yaw_spread_deg).
GroundTruth scenario_ground_truth(const Scenario& sc, uint64_t seed);
/// When the seed's ground truth ends its path run once: the start prefix of
/// scenario_ground_truth, then every segment of sc.path, s.
double scenario_path_end(const Scenario& sc, uint64_t seed);
/// The folder holding the built-in scenarios.
std::string builtin_scenario_dir();
/// Resolves a scenario name ("stationary") or a path to a .yaml file.
std::string resolve_scenario(const std::string& name_or_path);
/// Names of the built-in scenarios, sorted.
std::vector<std::string> list_scenarios();

}  // namespace fusionmap
