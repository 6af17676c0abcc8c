// Experiment 4's loss criterion for the proposed method can fire: the fused position std passes
// 0.10 m when the IPS is out long enough (the stress run's scenario), and never on the plain lap.
// Fusion only, nothing rendered.
#include <gtest/gtest.h>

#include <cstdio>

#include "experiment/experiment_common.hpp"
#include "experiment/paper_experiment.hpp"
#include "sim/simulator.hpp"

namespace fusionmap::experiment {
namespace {

/// The first and last lost sample after the first good one, as the operator counts them (-1: none).
std::pair<double, double> lost_span(const std::string& scenario_name, uint64_t seed, double lost_std_m) {
  const SimulationResult sim = simulate(scenario(scenario_name, 65.0), seed);
  const OdometryStatus s = fused_status(fuse(sim.dataset), lost_std_m);
  double first = -1, last = -1;
  bool started = false;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    started = started || s.ok[i];
    if (s.ok[i] || !started) continue;
    if (first < 0) first = s.t[i];
    last = s.t[i];
  }
  return {first, last};
}

TEST(MappingTime, TheProposedLossCriterionFiresInALongIpsOutageAndNotOtherwise) {
  const InterventionModel model;
  for (uint64_t seed : {1, 2, 3}) {
    const auto [first, last] = lost_span(kMappingOutageScenario, seed, model.proposed_lost_std_m);
    const auto plain = lost_span(model.scenario, seed, model.proposed_lost_std_m);
    std::printf("seed %llu: lost from %.1f to %.1f s with the IPS out 12-57 s; on the plain lap %.1f to %.1f s\n",
                static_cast<unsigned long long>(seed), first, last, plain.first, plain.second);
    // Lost only inside the outage, well after it began (wheels and IMU carry it for a while), and
    // found again within 2 s of the IPS's return.
    EXPECT_GT(first, 12.0 + 10.0) << seed;
    EXPECT_LT(first, 57.0) << seed;
    EXPECT_LT(last, 57.0 + 2.0) << seed;
    EXPECT_LT(plain.first, 0.0) << seed << ": the plain lap is never lost";
  }
}

}  // namespace
}  // namespace fusionmap::experiment
