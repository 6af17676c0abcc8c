#pragma once
// Bag fusion one message at a time, for live input (the ROS node in src/ros/). It converts with
// the same SourceConverter and starts and runs the same engine as fuse_bag, so a stream of a
// bag's messages ends where fuse_bag does, whatever the arrival order within history_length:
//   - before the filter starts, measurements are held until they span history_length of stamp
//     time; then the earliest direct one with finite values starts it, as in fuse_bag;
//   - after that, each measurement goes to the engine as it arrives (the engine replays late ones);
//   - with wait_for_mountings (live input), a message whose mounting neither the config nor the
//     static transforms give yet holds the whole input, in arrival order, until /tf_static places
//     it or mounting_wait_s of receipt time has passed (then the identity applies, and a notice
//     says so). So a latched /tf_static that arrives after the first IMU message changes nothing.
#include <optional>
#include <string>
#include <vector>

#include "fusion/bag_fusion.hpp"
#include "fusion/bag_measurements.hpp"

namespace fusionmap::fusion {

class BagFusionStream {
 public:
  explicit BagFusionStream(BagFusionConfig cfg);
  BagFusionStream(const BagFusionStream&) = delete;
  BagFusionStream& operator=(const BagFusionStream&) = delete;

  const BagFusionConfig& config() const { return cfg_; }
  /// The configured sources, in sensor order.
  const std::vector<SourceRef>& sources() const { return sources_; }
  /// Adds /tf_static transforms; mountings are resolved on each source's first message. Messages
  /// held for a mounting are then fused, unless one is still missing.
  void add_static_transforms(const ros::TfMessage& m);
  /// Live input: hold messages for mountings (above), up to `wait_s` of receipt time.
  void wait_for_mountings(double wait_s);
  /// Live input: the dynamic /tf, for pose sources in another frame (SourceConverter).
  void set_transform_lookup(const TransformLookup& f);

  /// Converts and fuses one message of sources()[source]. Throws Error as SourceConverter does.
  void push(int source, const SourceMessage& msg);
  /// What happened to held messages since the last call, for the log (and clears them).
  std::vector<std::string> take_notices();
  /// Starts the filter from what is held, if it has not started (the end of the input).
  void flush();
  /// A measurement made here rather than read from a message (a kReset for set_pose). Throws
  /// Error when the filter has not started.
  void apply(const Measurement& m);

  bool started() const { return engine_ != nullptr; }
  /// The filter's time, state and covariance (only once started()).
  double time() const { return engine_->time(); }
  const Vec<15>& state() const { return engine_->ekf().x(); }
  const Mat<15>& covariance() const { return engine_->ekf().P(); }
  /// The estimate predicted to t from the current state (only once started()).
  void estimate_at(double t, Vec<15>& x, Mat<15>& P) const { engine_->estimate_at(t, x, P); }
  /// The counters, the mountings and the engine's per-sensor statistics so far.
  BagFusionRun summary() const;
  /// Measurements held before the start.
  std::size_t held() const { return held_.size(); }
  /// The state checks (fusion/health.hpp, as fuse-bag runs them): whether the filter passes them
  /// now, and what failed when it does not. Each failure is also a notice and an event in
  /// summary().health.
  bool healthy() const { return health_.healthy(); }
  const std::string& health_detail() const { return health_.detail(); }
  const HealthReport& health_report() const { return run_.health; }

 private:
  void try_start(bool at_end);
  void fuse(int source, const SourceMessage& msg);
  /// Fuses the held messages in order while their mountings resolve; `give_up` first turns the
  /// waiting off.
  void drain(bool give_up);
  /// The engine's push, then the state checks.
  CorrectResult push_checked(const Measurement& m);

  struct Held {
    int source;
    std::vector<uint8_t> data;
    std::string type, definition;
    double t_receipt;
  };
  std::vector<Held> waiting_;       ///< Held for a mounting, in arrival order.
  double mounting_wait_s_ = 0.0;    ///< 0: not waiting (offline: the bag's transforms are all known).
  std::vector<std::string> notices_;
  BagFusionConfig cfg_;
  StaticTransforms tf_;
  std::vector<SourceRef> sources_;
  std::vector<SourceConverter> converters_;
  BagFusionRun run_;
  StateHealth<Full3DState> health_;
  std::vector<Measurement> held_, scratch_;
  std::unique_ptr<BagEngine> engine_;
};

}  // namespace fusionmap::fusion
