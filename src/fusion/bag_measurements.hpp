#pragma once
// Measurements from ROS messages, one message at a time, one converter per configured source,
// each taking its messages into base_link with the source's mounting (fusion/extrinsics.hpp).
// fuse_bag feeds it a bag's messages; the ROS node (src/ros/) feeds it what it receives, so both
// read a message with the same code.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "fusion/bag_fusion.hpp"
#include "fusion/measurement.hpp"

namespace fusionmap::fusion {

/// A configured source and its sensor index (its place in the config's source order).
struct SourceRef {
  SourceKind kind;
  const BagSource* source;
  int sensor;
};

/// Every configured source in sensor order: odometry, imu, pose, twist, ips, range lists.
std::vector<SourceRef> configured_sources(const BagFusionConfig& cfg);

/// Whether a source of this kind reads messages of this ROS type (e.g. "sensor_msgs/Imu").
bool source_accepts(SourceKind kind, const std::string& type);
/// The type names a kind reads, for messages.
const char* source_type_names(SourceKind kind);

/// One serialised message as a bag stores it and a ROS subscriber receives it.
struct SourceMessage {
  const std::vector<uint8_t>& data;
  const std::string& type;        ///< e.g. "sensor_msgs/Imu".
  const std::string& definition;  ///< The publisher's message definition (checked for hedge_pos).
  double t_receipt;               ///< When it was recorded or received, s (stamps header-less messages).
};

/// Thrown by a converter that waits for its mounting (wait_for_mounting) when the message's frame
/// is neither configured nor in the static transforms yet. Not an Error: the caller holds the
/// message and tries again when transforms arrive.
struct MountingPending {
  std::string topic;
  std::string frame;
};

/// The pose of frame `source` in frame `target` at time t from the dynamic /tf (a live node's tf
/// buffer); empty when it does not have it.
using TransformLookup = std::function<std::optional<Eigen::Isometry3d>(const std::string& target,
                                                                      const std::string& source, double t)>;

/// One source's messages into measurements, in arrival order: per-source sequence numbers, the
/// mounting resolved on the first message, one channel per range anchor.
class SourceConverter {
 public:
  SourceConverter(const SourceRef& ref, const BagFusionConfig& cfg, const StaticTransforms& tf);
  /// Live input: while on, a message whose mounting cannot be resolved yet throws
  /// MountingPending (nothing is counted or cached). Turned off, the identity applies and the
  /// mounting's source says that /tf_static did not place it in time.
  void wait_for_mounting(bool on) {
    gave_up_waiting_ = wait_for_mounting_ && !on;
    wait_for_mounting_ = on;
  }
  /// Live input: poses in a frame /tf_static does not connect to the world frame are looked up
  /// here at their stamp (robot_localization's tf lookup), and skipped when it has nothing.
  void set_transform_lookup(TransformLookup f) { lookup_ = std::move(f); }
  /// Whether the mounting is resolved (after the first message).
  bool mounted() const { return ext_.has_value(); }
  /// Appends the message's measurements to `out` and counts it in `run` (messages, repairs,
  /// skips, and the source's mounting on its first message). Throws Error on a message of the
  /// wrong type, one that does not decode, or an anchor it cannot place.
  void convert(const SourceMessage& msg, BagFusionRun& run, std::vector<Measurement>& out);

 private:
  const Extrinsic& extrinsic(BagFusionRun& run, const std::string& frame,
                             const std::optional<Eigen::Isometry3d>& from_calibration = std::nullopt);
  void odometry(const SourceMessage& msg, BagFusionRun& run, std::vector<Measurement>& out);
  void imu(const SourceMessage& msg, BagFusionRun& run, std::vector<Measurement>& out);
  void pose(const SourceMessage& msg, BagFusionRun& run, std::vector<Measurement>& out);
  void twist(const SourceMessage& msg, BagFusionRun& run, std::vector<Measurement>& out);
  void hedge(const SourceMessage& msg, BagFusionRun& run, std::vector<Measurement>& out);
  void range(const SourceMessage& msg, BagFusionRun& run, std::vector<Measurement>& out);
  /// The pose part of a message (base_link in the world; covariance in x y z roll pitch yaw):
  /// as a pose, relative to the first one (`relative`), or as the velocity since the previous
  /// one (`differential`), as robot_localization's preparePose.
  void pose_part(const Eigen::Isometry3d& T_world_base, const Eigen::Matrix<double, 6, 6>& cov, double t,
                 BagFusionRun& run, std::vector<Measurement>& out);
  /// two_d_mode: z, roll, pitch, vz, vroll, vpitch and az measured as 0 (variance 1e-6).
  void pin_to_plane(double t, std::vector<Measurement>& out) const;
  /// The gate of a part (0 pose, 1 twist, 2 acceleration): its own threshold, else the source's.
  double part_gate(int part) const;

  struct PoseMemory {
    Eigen::Isometry3d T_world_base;
    Eigen::Matrix<double, 6, 6> cov;
    double t;
  };

  SourceRef ref_;
  const BagFusionConfig& cfg_;
  const StaticTransforms& tf_;
  uint64_t seq_ = 0;                     ///< Per-source message count (the measurements' seq).
  std::optional<Extrinsic> ext_;         ///< Resolved on the first message.
  std::map<std::string, int> channel_of_;  ///< range sources: one channel per anchor frame.
  std::optional<PoseMemory> previous_;     ///< differential: the last pose part.
  std::optional<Eigen::Isometry3d> zero_;  ///< relative: the first pose, the zero point.
  bool placed_ = false;                    ///< place_at_first_fix: the placing reset is out.
  bool wait_for_mounting_ = false;
  bool gave_up_waiting_ = false;
  TransformLookup lookup_;
};

/// The channels of a source's measurements (process_before orders by them): a message's parts,
/// then those that fusionmap derives from them.
enum SourceChannel : int {
  kChannelPose = 0,          ///< Odometry pose, pose, IMU orientation (and ips position).
  kChannelTwist = 1,         ///< Odometry twist, twist, IMU angular velocity (and ips heading).
  kChannelAcceleration = 2,  ///< IMU linear acceleration.
  kChannelDifferential = 3,  ///< _differential: the pose part as a velocity.
  /// two_d_mode: z, roll, pitch = 0. After the message's own parts, so that one of those, not a
  /// pin, starts the filter (robot_localization starts from the first measurement it fuses).
  kChannelPlanePose = 4,
  kChannelPlaneTwist = 5,    ///< two_d_mode: vz, vroll, vpitch, az = 0.
};

}  // namespace fusionmap::fusion
