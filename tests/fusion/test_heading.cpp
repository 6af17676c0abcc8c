// Heading acquisition from an unknown start heading (fusion/heading_hypotheses.hpp).
#include <gtest/gtest.h>

#include "fusion_test_util.hpp"

namespace fusionmap::fusion {

using namespace fusionmap::test;

namespace {
/// paper_v030_w078 started `offset_deg` off the filter's prior, without the systematic errors.
Scenario offset_start(double offset_deg) {
  Scenario sc = without_systematic_errors(builtin("paper_v030_w078"));
  sc.start.z() += offset_deg * kPi / 180.0;
  // Rest, then turn onto the path's heading, as start_yaw_spread_deg would.
  PathSegment rest, turn;
  rest.type = PathSegment::Type::kWait;
  rest.duration_s = 1.0;
  turn.type = PathSegment::Type::kTurn;
  turn.angle_rad = -offset_deg * kPi / 180.0;
  sc.path.insert(sc.path.begin(), {rest, turn});
  sc.duration_s = 40.0;  // The path repeats: keep the prefix to one pass.
  return sc;
}
}  // namespace

// 170 degrees off: one filter, started at the prior, does not recover (its linearisation is
// that far wrong); four hypotheses 90 degrees apart find the heading and end as good as a filter
// told the truth.
TEST(HeadingHypotheses, AcquireAHeadingFarFromThePrior) {
  const Scenario sc = offset_start(170.0);
  FusionConfig one = default_fusion_config();
  one.heading_hypotheses = 1;
  FusionConfig four = default_fusion_config();
  four.heading_hypotheses = 4;
  const FusedResult r1 = simulate_and_fuse(sc, 2, one);
  const FusedResult r4 = simulate_and_fuse(sc, 2, four);
  const HeadingFigures h1 = heading_figures(r1), h4 = heading_figures(r4);
  std::printf("170 deg off: one hypothesis ATE %.1f mm (max %.1f), yaw rmse %.1f deg | four: ATE %.1f mm (max %.1f), "
              "yaw rmse %.1f deg, decided at %.1f s (hypothesis %d), yaw std < 2 deg after %.1f s\n",
              r1.ate.translation_m.mean * 1e3, r1.ate.translation_m.max * 1e3, h1.yaw_rmse_deg,
              r4.ate.translation_m.mean * 1e3, r4.ate.translation_m.max * 1e3, h4.yaw_rmse_deg,
              r4.run.heading_decided_at, r4.run.heading_hypothesis, h4.t_std_below_2deg);
  EXPECT_EQ(r4.run.heading_hypotheses_left, 1);
  EXPECT_EQ(r4.run.heading_hypothesis, 2) << "the one started 180 degrees from the prior";
  EXPECT_GT(r4.run.heading_decided_at, 0.0);
  // Measured: decided at 4.4 s; ATE 7.8 mm with four, 35.3 mm with one. Bounds at 1.5x.
  EXPECT_LT(r4.run.heading_decided_at, 6.6);
  EXPECT_LT(r4.ate.translation_m.mean, 0.0117);
  EXPECT_LT(r4.ate.translation_m.mean, 0.5 * r1.ate.translation_m.mean);
  const double final_yaw_error = std::abs(wrap_angle(r4.run.filtered.back().x[PlanarState::kYaw] -
                                                     yaw_from_quat(r4.sim.dataset.groundtruth.back().q)));
  EXPECT_LT(final_yaw_error, 2.0 * kPi / 180.0);
}

// Near the prior, the hypotheses change nothing that matters: the configured one is kept.
TEST(HeadingHypotheses, KeepTheConfiguredHeadingWhenItIsRight) {
  const Scenario sc = offset_start(10.0);
  FusionConfig one = default_fusion_config();
  one.heading_hypotheses = 1;
  const FusedResult r1 = simulate_and_fuse(sc, 3, one);
  const FusedResult r4 = simulate_and_fuse(sc, 3, default_fusion_config());
  std::printf("10 deg off: ATE %.2f mm with one hypothesis, %.2f mm with four (kept %d, decided at %.1f s)\n",
              r1.ate.translation_m.mean * 1e3, r4.ate.translation_m.mean * 1e3, r4.run.heading_hypothesis,
              r4.run.heading_decided_at);
  EXPECT_EQ(r4.run.heading_hypothesis, 0);
  EXPECT_LT(r4.ate.translation_m.mean, 1.05 * r1.ate.translation_m.mean);
  EXPECT_LT(r4.ate.translation_m.mean, 0.0067) << "measured 4.45 mm";
}

}  // namespace fusionmap::fusion
