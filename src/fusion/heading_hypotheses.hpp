#pragma once
// Heading acquisition for a robot whose start heading is unknown. The D435i has no magnetometer
// and the IPS gives position only, so the heading comes from motion. One EKF started with a
// heading prior far from the truth (beyond about 135 degrees here) linearises badly and may not
// recover. So several filters start side by side, at headings spread evenly round the circle,
// each with the configured heading std, and take the same measurements. Each accumulates the NIS
// of its IPS fixes (capped, so that one multipath fix cannot decide), whether the gate accepted
// them or not; a filter whose sum exceeds the best one's by kPruneMargin is dropped (a
// likelihood ratio below e^-15). When one is left it runs alone. Until then the output is the
// leading filter's; the lead changes only to a filter better by kSwitchMargin, so that while the
// robot stands still (every heading explains the fixes) the output does not hop between them.
#include <vector>

#include "fusion/engine.hpp"

namespace fusionmap::fusion {

class HeadingHypotheses {
 public:
  using Engine = FusionEngine<PlanarMotionModel>;
  static constexpr double kNisCap = 16.0;       ///< Per fix, a 2-dof NIS beyond this counts as this.
  static constexpr double kPruneMargin = 30.0;  ///< Score gap that drops a hypothesis.
  static constexpr double kSwitchMargin = 6.0;  ///< Score gap that hands the lead to another one.

  /// `score_sensor`: the sensor whose NIS tells the hypotheses apart (the IPS).
  HeadingHypotheses(std::vector<Engine> engines, int score_sensor);

  /// Gives m to every hypothesis still alive and prunes; returns the best one's result.
  CorrectResult push(const Measurement& m);
  const Engine& best() const { return engines_[best_]; }
  Engine& best() { return engines_[best_]; }
  int alive() const { return alive_; }
  /// Time of the measurement after which one hypothesis was left (-1 while several are).
  double decided_at() const { return decided_at_; }
  int best_index() const { return static_cast<int>(best_); }

 private:
  void prune(double t);

  std::vector<Engine> engines_;
  std::vector<double> score_;
  std::vector<bool> alive_flag_;
  int score_sensor_;
  int alive_;
  std::size_t best_ = 0;
  double decided_at_ = -1.0;
};

}  // namespace fusionmap::fusion
