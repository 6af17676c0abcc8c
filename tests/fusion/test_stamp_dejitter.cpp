// Recovering a fixed-rate stream's sampling instants from late, jittery arrival stamps.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.hpp"
#include "fusion/stamp_dejitter.hpp"
#include "fusion_test_util.hpp"

namespace fusionmap::fusion {

namespace {
double rms(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}
}  // namespace

// 50 Hz samples arriving 1-6 ms late (uniform), with 2 % of them dropped: the recovered instants
// give interval errors a fraction of the raw stamps', stay within the smallest delay of the
// truth, and step over the dropped samples by whole periods.
TEST(StampDejitter, RecoversTheSamplingInstants) {
  Rng rng(3, "dejitter");
  std::vector<double> truth, arrival;
  for (int k = 0; k < 3000; ++k) {
    if (rng.bernoulli(0.02)) continue;
    truth.push_back(0.02 * k);
    arrival.push_back(0.02 * k + rng.uniform(0.001, 0.006));
  }
  const DejitteredStamps dj = dejitter_stamps(arrival);
  EXPECT_NEAR(dj.period_s, 0.02, 2e-4);
  std::vector<double> raw_err, fixed_err, offset;
  for (std::size_t k = 1; k < truth.size(); ++k) {
    const double dt = truth[k] - truth[k - 1];
    raw_err.push_back((arrival[k] - arrival[k - 1]) - dt);
    fixed_err.push_back((dj.t[k] - dj.t[k - 1]) - dt);
    offset.push_back(dj.t[k] - truth[k]);
  }
  std::printf("interval error rms: %.3f ms from the arrival stamps, %.3f ms recovered; offset %.2f-%.2f ms\n",
              1e3 * rms(raw_err), 1e3 * rms(fixed_err), 1e3 * *std::min_element(offset.begin(), offset.end()),
              1e3 * *std::max_element(offset.begin(), offset.end()));
  EXPECT_LT(rms(fixed_err), 0.2 * rms(raw_err));
  for (std::size_t k = 50; k < offset.size(); ++k) {  // After the envelope has settled.
    EXPECT_GE(offset[k], 0.001 - 1e-9) << k;          // Never before the true instant plus the least delay...
    EXPECT_LE(offset[k], 0.004) << k;                 // ...and below the typical arrival (measured <= 3.8 ms).
  }
}

TEST(StampDejitter, ShortStreamsAreLeftAsTheyAre) {
  const std::vector<double> a{0.0, 0.021, 0.039};
  const DejitteredStamps dj = dejitter_stamps(a);
  EXPECT_EQ(dj.t, a);
  EXPECT_EQ(dj.period_s, 0.0);
}

// In fusion: the wheel speeds from de-jittered stamps, on the default simulation (whose wheel
// stamps arrive 1-6 ms late), give a lower ATE than differencing the arrival stamps.
TEST(StampDejitter, LowersTheFusedErrorWithArrivalStamps) {
  double with = 0, without = 0;
  for (int seed = 1; seed <= 3; ++seed) {
    Scenario sc = test::without_systematic_errors(test::builtin("paper_v030_w078"));
    sc.wheels.stamp_delay_min_s = 0.001;
    sc.wheels.stamp_delay_max_s = 0.006;
    FusionConfig cfg = default_fusion_config();
    with += test::simulate_and_fuse(sc, seed, cfg).ate.translation_m.mean / 3;
    cfg.wheels.dejitter_stamps = false;
    without += test::simulate_and_fuse(sc, seed, cfg).ate.translation_m.mean / 3;
  }
  std::printf("wheel stamps 1-6 ms late: ATE %.2f mm de-jittered, %.2f mm from the arrival stamps\n", with * 1e3,
              without * 1e3);
  EXPECT_LT(with, 0.8 * without);
  EXPECT_LT(with, 0.0068) << "measured 4.50 mm";
}

}  // namespace fusionmap::fusion
