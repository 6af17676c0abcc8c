// PlanarStream (fusion/planar_stream.hpp) fed one measurement at a time, with no look-ahead, as
// the live node feeds it: it must give what run_fusion gives over the whole dataset. The start
// (held until the IPS's start window closes, or history_length of data), the outputs and the
// heading hypotheses are the same code; these tests check that holding changes nothing.
#include <gtest/gtest.h>

#include <cstdio>

#include "fusion/planar_stream.hpp"
#include "fusion/sensor_set.hpp"
#include "fusion_test_util.hpp"
#include "io/librsf.hpp"
#include "test_util.hpp"

namespace fusionmap::fusion {
namespace {

/// What a live front end does: the dataset's measurements one at a time, no look-ahead.
std::vector<FusedSample> streamed(const Dataset& d, FusionConfig cfg, const RunOptions& ro) {
  cfg.finalize();
  PreprocessReport rep;
  std::vector<Measurement> ms = make_measurements(d, cfg, rep);
  if (!ro.arrival_order) std::stable_sort(ms.begin(), ms.end(), process_before);
  PlanarStream s(cfg, ro, sensor_set(cfg, d).absolute_position());
  std::size_t before_start = 0;
  for (const Measurement& m : ms) {
    s.push(m);
    if (!s.started()) ++before_start;
  }
  s.finish();
  std::printf("  held %zu of %zu measurements before the start; %s\n", before_start, ms.size(), s.start().c_str());
  EXPECT_GT(before_start, 0u) << "the stream should have had to wait for its start window";
  return s.outputs();
}

/// Largest position and yaw difference, and whether the samples are the same times.
void expect_same(const std::vector<FusedSample>& a, const std::vector<FusedSample>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  double dp = 0, dyaw = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].t, b[i].t) << what << " sample " << i;
    dp = std::max(dp, (a[i].x.head<2>() - b[i].x.head<2>()).norm());
    dyaw = std::max(dyaw, std::abs(a[i].x[PlanarState::kYaw] - b[i].x[PlanarState::kYaw]));
    EXPECT_EQ(a[i].healthy, b[i].healthy) << what << " sample " << i;
    EXPECT_EQ(a[i].hypothesis, b[i].hypothesis) << what << " sample " << i;
  }
  std::printf("%s: %zu outputs, largest difference %.3g m, %.3g rad\n", what, a.size(), dp, dyaw);
  EXPECT_EQ(dp, 0.0) << what;
  EXPECT_EQ(dyaw, 0.0) << what;
}

TEST(PlanarStream, FedOneAtATimeItGivesWhatRunFusionGivesFromIpsFixes) {
  const SimulationResult sim = simulate(test::builtin("paper_v030_w078"), 2);
  const FusionConfig cfg = default_fusion_config();  // Four heading hypotheses, started from the fixes.
  for (const bool arrival : {true, false}) {
    RunOptions ro;
    ro.arrival_order = arrival;
    FusionConfig c = cfg;
    c.finalize();
    const FusionRun run = run_fusion(sim.dataset, c, ro);
    expect_same(run.filtered, streamed(sim.dataset, cfg, ro), arrival ? "fixes, arrival order" : "fixes, time order");
  }
}

TEST(PlanarStream, FedOneAtATimeItGivesWhatRunFusionGivesFromAWindowOfRanges) {
  test::TempDir tmp;
  RsfImportOptions opt;
  const std::string dir = std::string(FUSIONMAP_TEST_DATA_DIR) + "/labyrinth-uwb";
  import_librsf(dir + "/Indoor_UWB_Input.txt", tmp.file("labyrinth"), opt);
  DatasetReadOptions dro;
  dro.ranges = dro.require_ranges = true;
  dro.ips = false;
  dro.wheel_input = WheelInput::kSpeeds;
  dro.imu = false;
  dro.groundtruth = false;
  const Dataset d = read_dataset(tmp.file("labyrinth"), dro);
  FusionConfig cfg = load_fusion_config(builtin_config_path("uwb_wheels.yaml"));
  cfg.finalize();
  const FusionRun run = run_fusion(d, cfg, {});
  expect_same(run.filtered, streamed(d, cfg, {}), "real UWB ranges");
}

TEST(PlanarStream, WithoutAnIpsItStartsAfterHistoryLengthAtTheEarliestStamp) {
  const SimulationResult sim = simulate(test::builtin("paper_v015_w039"), 1);
  FusionConfig cfg = default_fusion_config();
  cfg.ips.enabled = false;
  cfg.finalize();
  const FusionRun run = run_fusion(sim.dataset, cfg, {});
  expect_same(run.filtered, streamed(sim.dataset, cfg, {}), "dead reckoning");
}

TEST(PlanarStream, AHealthResetWaitsForTheNextFixesAndStillRecovers) {
  // A wheelbase off by 2x without the IMU: the filter fails its checks and is re-localised. Offline
  // the reset reads the next fixes ahead; live it waits for them and goes in at the failure's time.
  SimulationResult sim = simulate(test::builtin("paper_v030_w078"), 3);
  sim.dataset.calibration.wheelbase_m *= 2.0;
  FusionConfig cfg = default_fusion_config();
  cfg.imu.enabled = false;
  cfg.wheels.config[kRlVyaw] = true;
  cfg.finalize();
  const FusionRun run = run_fusion(sim.dataset, cfg, {});
  cfg.finalize();
  PreprocessReport rep;
  const std::vector<Measurement> ms = make_measurements(sim.dataset, cfg, rep);
  PlanarStream s(cfg, {}, true);
  for (const Measurement& m : ms) s.push(m);
  s.finish();
  std::printf("offline: %zu failures, %d resets scheduled; live: %zu failures, %d resets scheduled\n",
              run.health.events.size(), run.health.resets_scheduled, s.health().events.size(),
              s.health().resets_scheduled);
  ASSERT_GT(run.health.resets_scheduled, 0) << "the case must exercise a reset";
  EXPECT_GT(s.health().resets_scheduled, 0);
  EXPECT_FALSE(s.health().ok());
  const AteResult offline = test::ate_of(sim.dataset.groundtruth, to_trajectory(run.filtered));
  const AteResult live = test::ate_of(sim.dataset.groundtruth, to_trajectory(s.outputs()));
  std::printf("ATE offline %.1f mm, live %.1f mm\n", offline.translation_m.mean * 1e3, live.translation_m.mean * 1e3);
  EXPECT_LT(live.translation_m.mean, 1.5 * offline.translation_m.mean + 0.01);
}

}  // namespace
}  // namespace fusionmap::fusion
