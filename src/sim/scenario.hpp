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
/// The folder holding the built-in scenarios.
std::string builtin_scenario_dir();
/// Resolves a scenario name ("stationary") or a path to a .yaml file.
std::string resolve_scenario(const std::string& name_or_path);
/// Names of the built-in scenarios, sorted.
std::vector<std::string> list_scenarios();

}  // namespace fusionmap
