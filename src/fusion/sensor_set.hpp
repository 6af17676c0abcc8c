#pragma once
// Which sensors a fusion run uses, and what that leaves unmeasured. fusionmap fuses any subset of
// IPS (fixes or raw ranges), paired-beacon heading, wheels, IMU and visual odometry: a sensor
// fuses when the configuration enables it and the dataset holds its data, and every state variable
// that no fused sensor measures is only predicted by the motion model. The summary says so.
#include <string>
#include <vector>

#include "fusion/config.hpp"
#include "io/dataset.hpp"

namespace fusionmap::fusion {

struct SensorSet {
  bool ips_fixes = false;     ///< IPS position fixes (ips.mode: position).
  bool ips_ranges = false;    ///< Raw beacon distances (ips.mode: ranges).
  bool ips_heading = false;   ///< Paired-beacon heading.
  bool wheels = false;
  bool gyro = false;
  bool accel = false;
  bool vo = false;
  bool absolute_position() const { return ips_fixes || ips_ranges; }
  /// Names of the sensors in use, e.g. "IPS fixes, wheels (ticks), IMU gyro".
  std::vector<std::string> used;
  /// Planar state variables measured by a fused sensor (directly, or through the IPS model).
  std::vector<std::string> measured;
  /// Planar state variables no fused sensor measures directly: only predicted, or observed
  /// through the others over time (yaw through the track of the IPS fixes against the wheels).
  std::vector<std::string> predicted_only;
};

SensorSet sensor_set(const FusionConfig& cfg, const Dataset& d);

/// Lines for the CLI: the sensors in use, the variables only predicted, and what it means for the
/// output frame when there is no absolute position source.
std::vector<std::string> describe(const SensorSet& s);

}  // namespace fusionmap::fusion
