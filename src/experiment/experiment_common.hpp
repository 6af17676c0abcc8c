#pragma once
// What the experiments' runs share: a scenario rendered into a scratch directory, the two
// methods' odometry, and scoring helpers. Internal to src/experiment.
#include <string>

#include "eval/metrics.hpp"
#include "fusion/runner.hpp"
#include "io/rgbd.hpp"
#include "mapping/mapper.hpp"
#include "sim/camera_writer.hpp"
#include "sim/scenario.hpp"
#include "sim/simulator.hpp"
#include "vo/vo_runner.hpp"

namespace fusionmap::experiment {

/// A scenario simulated into a scratch directory, with its camera stream at camera_hz rendered on
/// demand: a frame is rendered the first time a method loads it (sim/camera_writer.hpp),
/// byte-identical to a full render's, so a mapper that makes a node of 1 frame in 5 costs a fifth
/// of the rendering. The frames at prefetch_hz (every frame when it is camera_hz; 0 = none) are
/// rendered at once on `threads` cores: the ones the 1 Hz visual odometry reads. `in_memory`:
/// nothing is prefetched and no frame file written; each load renders its frame in memory (for a
/// method that reads every frame once).
struct Rendered {
  std::string dir;
  Scenario sc;
  SimulationResult sim;
  std::shared_ptr<const CameraStream> camera;
  RgbdSequence seq;
  Rendered(const std::string& d, Scenario s, uint64_t seed, double camera_hz, int threads, double prefetch_hz = -1,
           bool in_memory = false);
  ~Rendered();
  Rendered(const Rendered&) = delete;
  Rendered& operator=(const Rendered&) = delete;
  /// Frames rendered on demand (after the prefetch) so far.
  long frames_rendered_on_demand() const { return camera->rendered_on_demand(); }
};

/// A built-in scenario with its duration set.
Scenario scenario(const std::string& name, double duration_s);

/// The base method's odometry: VO with the gyro prior at 1 Hz (or `rate_hz`).
VoRun base_vo(const RgbdSequence& seq, const Dataset& d, double rate_hz = 1.0);

/// The proposed method: the default fusion config, with each output's relative-motion covariance.
fusion::FusionRun fuse(const Dataset& d);

/// Beyond the paper: the same EKF's offline RTS-smoothed trajectory, and the EKF fusing the raw
/// beacon ranges (tightly coupled) instead of the position fixes.
Trajectory smoothed(const Dataset& d);
Trajectory ranges_coupled(const Dataset& d);

/// The proposed method's odometry with its covariance, as `fusionmap fuse` writes it (the CSV
/// goes through csv_path).
mapping::OdometrySource fused_odometry(const fusion::FusionRun& f, const std::string& csv_path);

AteResult ate(const Trajectory& gt, const Trajectory& est, AlignMode mode);

/// The mapper's optimised node poses as a trajectory.
Trajectory node_trajectory(const mapping::MapRun& run);
/// The odometry poses the mapper was given for its nodes (MapNode::T_map_base), at the same stamps.
Trajectory node_odometry(const mapping::MapRun& run);

}  // namespace fusionmap::experiment
