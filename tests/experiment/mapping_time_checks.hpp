#pragma once
// Experiment 4's operator on one seed, checked on the runs `fusionmap experiment paper --quick`
// made (test_paper_experiment.cpp; a test of its own ran the same seed again): the base's 1 Hz
// visual odometry loses track on the mapping lap, and each loss becomes a simulated intervention
// (stop at the end of the move, back up, wait until re-localised, drive on); the fused odometry is
// never lost. Both maps are scored by when they first cover 95 % of the surface the first lap
// sees from the true poses.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "experiment/paper_experiment.hpp"
#include "sim/scenario.hpp"
#include "sim/trajectory.hpp"

namespace fusionmap::experiment {

inline void expect_mapping_time_runs(const std::vector<MappingTimeRun>& runs, const InterventionModel& model) {
  // Proposed, base, the base's sampling with the true odometry, the base with a VO that stays lost.
  ASSERT_EQ(runs.size(), 4u);
  for (const MappingTimeRun& r : runs) {
    std::printf("%s: map %s at %.1f s (%.1f %%), data %s at %.1f s (%.1f %%), %zu interventions, %d passes, %ld cells, "
                "%zu nodes, %.1f s simulated\n",
                r.method.c_str(), r.done ? "complete" : "not complete", r.mapping_time_s, 100 * r.final_coverage,
                r.data_done ? "complete" : "not complete", r.data_time_s, 100 * r.final_data_coverage,
                r.interventions.size(), r.passes, r.reachable_cells, r.nodes, r.simulated_s);
    for (const Intervention& iv : r.interventions) {
      std::printf("  lost %.1f stop %.1f wait %.1f resume %.1f%s\n", iv.t_lost_s, iv.t_stop_s, iv.wait_s, iv.resume_s,
                  iv.relocalised ? "" : " (not re-localised)");
    }
  }
  const MappingTimeRun& proposed = runs[0];
  const MappingTimeRun& base = runs[1];
  const MappingTimeRun& truth = runs[2];
  ASSERT_EQ(proposed.method, "proposed");
  ASSERT_EQ(truth.method, kTruth1Hz);
  ASSERT_EQ(runs[3].method, kBaseStaysLost);
  EXPECT_EQ(runs[3].reachable_cells, proposed.reachable_cells);
  // The true odometry is never lost; with the base's 1 Hz it is scored on the same surface.
  EXPECT_TRUE(truth.interventions.empty());
  EXPECT_EQ(truth.reachable_cells, proposed.reachable_cells);
  EXPECT_GT(truth.final_data_coverage, 0.5);
  // One lap plus its interventions: the base's first lap ends later by each intervention in it.
  double in_first_lap = 0;
  for (const Intervention& iv : base.interventions) {
    if (iv.t_stop_s <= proposed.one_lap_end_s + in_first_lap + 1e-9) in_first_lap += iv.resume_s - iv.t_stop_s;
  }
  EXPECT_NEAR(base.one_lap_end_s, proposed.one_lap_end_s + in_first_lap, 1e-9);
  EXPECT_NEAR(truth.one_lap_end_s, proposed.one_lap_end_s, 1e-9);
  // Both are scored against the same reachable surface: thousands of 5 cm cells.
  EXPECT_GT(proposed.reachable_cells, 10000);
  EXPECT_EQ(base.reachable_cells, proposed.reachable_cells);
  // The fused odometry is never lost; its map is complete within the first lap.
  EXPECT_TRUE(proposed.interventions.empty());
  EXPECT_TRUE(proposed.done);
  EXPECT_LT(proposed.mapping_time_s, proposed.simulated_s);
  // The 1 Hz VO is lost on the lap's arcs: each loss is an intervention, after its move ended,
  // with a wait of at least the model's, and the run grows by each intervention's time.
  ASSERT_FALSE(base.interventions.empty());
  double previous_resume = 0.0;
  for (const Intervention& iv : base.interventions) {
    EXPECT_GE(iv.t_stop_s, iv.t_lost_s - 1e-9);
    EXPECT_GE(iv.t_lost_s, previous_resume);
    EXPECT_GE(iv.wait_s, model.min_wait_s);
    EXPECT_LE(iv.wait_s, model.max_wait_s);
    EXPECT_GT(iv.resume_s, iv.t_stop_s + iv.wait_s);
    previous_resume = iv.resume_s;
  }
  EXPECT_GT(base.passes, static_cast<int>(base.interventions.size()));
  // The path driven has each intervention where the run says: at rest when it stopped, then
  // backing up, then at rest for the wait, then back where it stopped when it drives on.
  Scenario sc = load_scenario(resolve_scenario(model.scenario));
  sc.path = base.plan;
  sc.duration_s = scenario_path_end(sc, 1) - 1e-6;
  const GroundTruth gt = scenario_ground_truth(sc, 1);
  for (const Intervention& iv : base.interventions) {
    const KinematicState stop = gt.at(iv.t_stop_s), back = gt.at(iv.t_stop_s + 0.8);
    const KinematicState waiting = gt.at(iv.resume_s - segment_duration(PathSegment{PathSegment::Type::kStraight, 0.3}, sc.limits) - 0.5 * iv.wait_s);
    const KinematicState resumed = gt.at(iv.resume_s);
    EXPECT_NEAR(stop.v, 0.0, 1e-9) << iv.t_stop_s;
    EXPECT_NEAR(stop.w, 0.0, 1e-9) << iv.t_stop_s;
    EXPECT_LT(back.v, -0.05) << iv.t_stop_s;  // Backing up.
    EXPECT_NEAR(waiting.v, 0.0, 1e-9) << iv.t_stop_s;
    EXPECT_NEAR(std::hypot(waiting.x - stop.x, waiting.y - stop.y), model.backup_m, 1e-6) << iv.t_stop_s;
    EXPECT_NEAR(std::hypot(resumed.x - stop.x, resumed.y - stop.y), 0.0, 1e-6) << iv.t_stop_s;
  }
  // Coverage curves never fall, and the true-pose one is at least the optimised one at the end.
  for (const MappingTimeRun* r : {&proposed, &base}) {
    for (std::size_t i = 1; i < r->coverage_curve.size(); ++i) {
      EXPECT_GE(r->coverage_curve[i].second, r->coverage_curve[i - 1].second);
    }
    EXPECT_GE(r->final_data_coverage + 1e-9, r->final_coverage);
  }
  // The base's data takes longer to complete than the proposed's map.
  EXPECT_GT(base.data_time_s, proposed.mapping_time_s);
}

}  // namespace fusionmap::experiment
