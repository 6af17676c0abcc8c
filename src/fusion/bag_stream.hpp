#pragma once
// Bag fusion one message at a time, for live input (the ROS node in src/ros/). It converts with
// the same SourceConverter and starts and runs the same engine as fuse_bag, so a stream of a
// bag's messages ends where fuse_bag does, whatever the arrival order within history_length:
//   - before the filter starts, measurements are held until they span history_length of stamp
//     time; then the earliest direct one with finite values starts it, as in fuse_bag;
//   - after that, each measurement goes to the engine as it arrives (the engine replays late ones).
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
  /// Adds /tf_static transforms; mountings are resolved on each source's first message.
  void add_static_transforms(const ros::TfMessage& m) { tf_.add_static(m); }

  /// Converts and fuses one message of sources()[source]. Throws Error as SourceConverter does.
  void push(int source, const SourceMessage& msg);
  /// Starts the filter from what is held, if it has not started (the end of the input).
  void flush();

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

 private:
  void try_start(bool at_end);

  BagFusionConfig cfg_;
  StaticTransforms tf_;
  std::vector<SourceRef> sources_;
  std::vector<SourceConverter> converters_;
  BagFusionRun run_;
  std::vector<Measurement> held_, scratch_;
  std::unique_ptr<BagEngine> engine_;
};

}  // namespace fusionmap::fusion
