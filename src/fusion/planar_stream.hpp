#pragma once
// The planar fusion pipeline one measurement at a time. run_fusion (fusion/runner.hpp) feeds it a
// dataset's measurements; the live node (fusion/live_planar.hpp) feeds it what it receives. Both
// therefore start, gate, re-localise and sample with the same code:
//   - until the filter can start, measurements are held. With initialize_from_ips it starts once
//     the IPS's start window is closed by the data (5 fixes, or a fix past its span; a window of
//     ranges, fusion/start_fix.hpp); otherwise once the held measurements span history_length of
//     clock, at the earliest stamp among them. The held ones are then processed in order;
//   - each later measurement goes to the heading hypotheses and the health monitor;
//   - outputs fall on whole multiples of 1 / frequency, each sampled when the clock (arrival or
//     measurement time, RunOptions::arrival_order) passes it.
// After a health failure the reset needs the next absolute measurements: offline they are known
// (set_lookahead); live they are awaited and the reset is applied, at the failure's time, once
// they locate the robot.
#include <memory>
#include <string>
#include <vector>

#include "fusion/config.hpp"
#include "fusion/heading_hypotheses.hpp"
#include "fusion/health.hpp"
#include "fusion/runner.hpp"
#include "fusion/start_fix.hpp"

namespace fusionmap::fusion {

class PlanarStream {
 public:
  using Engine = FusionEngine<PlanarMotionModel>;

  /// `cfg` finalised. `absolute_position`: an IPS (fixes or ranges) is among the fused sensors.
  /// `reserve`: measurements expected (room for the smoother's records), 0 if unknown.
  PlanarStream(const FusionConfig& cfg, const RunOptions& opt, bool absolute_position, std::size_t reserve = 0);

  /// Offline: every measurement of the run, in the order push() will get them. The start and the
  /// health resets then read ahead in it, and the start's time is the earliest stamp of all.
  void set_lookahead(const std::vector<Measurement>* all) { all_ = all; }

  /// One measurement, in arrival order (or time order when !arrival_order). Throws Error when the
  /// data cannot start the filter (a closed IPS start window that locates nothing).
  void push(const Measurement& m);
  /// The end of the input: starts the filter from what is held if it has not started (throws
  /// Error when it cannot), and samples the outputs up to the last clock.
  void finish();

  bool started() const { return hyp_ != nullptr; }
  /// The outputs sampled so far; take_outputs() moves them out (the live node).
  const std::vector<FusedSample>& outputs() const { return out_; }
  std::vector<FusedSample> take_outputs();
  /// The leading filter (only once started()).
  const Engine& best() const { return hyp_->best(); }
  const HeadingHypotheses& hypotheses() const { return *hyp_; }
  double t_init() const { return t0_; }
  const std::string& start() const { return start_; }
  /// What the data changed in the process noise (no gyro), for the log; empty if nothing.
  const std::string& process_noise_note() const { return process_noise_note_; }
  const HealthReport& health() const { return health_; }
  long measurements() const { return measurements_; }
  long before_init() const { return before_init_; }
  std::size_t held() const { return held_.size(); }
  /// The latest clock seen (arrival or measurement time, as the order).
  double clock() const { return t_last_; }
  /// Lines for the log since the last call: the start, health failures and resets.
  std::vector<std::string> take_notices();

 private:
  bool try_start(bool at_end);
  void start_from(const std::vector<Measurement>& window, double t0, const IpsLocation& loc);
  void process(const Measurement& m);
  void output(double t);
  void on_failure(HealthIssue issue);
  void try_pending_reset();

  FusionConfig cfg_;
  RunOptions opt_;
  bool absolute_;
  std::size_t reserve_;
  const std::vector<Measurement>* all_ = nullptr;
  std::size_t pushed_ = 0;  ///< Measurements pushed so far (the index into all_).
  std::vector<Measurement> held_;
  std::unique_ptr<HeadingHypotheses> hyp_;
  HealthMonitor monitor_;
  HealthReport health_;
  double period_ = 0.0;
  long k_out_ = 0;
  double t0_ = 0.0;
  double t_last_ = 0.0;
  bool any_clock_ = false;
  long measurements_ = 0;
  long before_init_ = 0;
  std::string start_;
  std::vector<FusedSample> out_;
  std::vector<std::string> notices_;
  /// A reset waiting for the absolute measurements after a failure (live input).
  bool pending_reset_ = false;
  std::size_t pending_event_ = 0;  ///< Its entry in health_.events.
  double pending_t_ = 0.0, pending_yaw_ = 0.0, pending_var_yaw_ = 0.0;  ///< The filter at the failure.
  std::vector<Measurement> since_failure_;
  std::string process_noise_note_;
};

}  // namespace fusionmap::fusion
