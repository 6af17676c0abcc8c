// The percentile bootstrap of the experiments' report (eval/bootstrap.hpp): exact where the data
// leave no doubt, seeded, and near its nominal coverage where enough runs are given.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "eval/bootstrap.hpp"
#include "test_util.hpp"

namespace fusionmap {
namespace {

TEST(Bootstrap, ARatioThatIsTheSameOnEveryRunHasNoWidth) {
  const Interval i = bootstrap_ratio_of_means({3, 6, 9, 12}, {1, 2, 3, 4});
  EXPECT_DOUBLE_EQ(i.estimate, 3.0);
  EXPECT_NEAR(i.lo, 3.0, 1e-12);
  EXPECT_NEAR(i.hi, 3.0, 1e-12);
  EXPECT_EQ(i.n, 4);
  EXPECT_EQ(format_ratio(i), "3.0x [3.0, 3.0]");
}

TEST(Bootstrap, TheRatioIsOfTheMeansNotTheMeanOfTheRatios) {
  // Runs 10/1 and 10/10: their ratios 10 and 1 average 5.5; the ratio of the means is 20/11.
  const Interval i = bootstrap_ratio_of_means({10, 10}, {1, 10});
  EXPECT_DOUBLE_EQ(i.estimate, 20.0 / 11.0);
  // Every resample of two runs is one of (a, a), (a, b), (b, b): 10, 20/11 and 1.
  EXPECT_GE(i.lo, 1.0);
  EXPECT_LE(i.hi, 10.0);
  EXPECT_TRUE(i.contains(i.estimate));
}

TEST(Bootstrap, OneRunGivesNoInterval) {
  const Interval i = bootstrap_ratio_of_means({4}, {2});
  EXPECT_FALSE(i.has_interval());
  EXPECT_EQ(i.lo, 2.0);
  EXPECT_EQ(i.hi, 2.0);
  EXPECT_EQ(format_ratio(i), "2.0x");
}

TEST(Bootstrap, TheSameSeedGivesTheSameIntervalAndAnotherSeedAnother) {
  // Twelve runs: with five, the resampled ratios take few distinct values and a quantile can
  // land on the same one for two seeds.
  const std::vector<double> a{63.0, 156.2, 342.2, 286.1, 120.0, 90.1, 143.1, 252.6, 241.2, 37.5, 169.2, 499.9},
      b{16.7, 15.5, 19.0, 16.3, 14.0, 9.8, 22.2, 13.5, 11.8, 23.4, 9.4, 24.8};
  const Interval x = bootstrap_ratio_of_means(a, b), y = bootstrap_ratio_of_means(a, b);
  EXPECT_EQ(x.lo, y.lo);
  EXPECT_EQ(x.hi, y.hi);
  BootstrapOptions other;
  other.seed = 2;
  const Interval z = bootstrap_ratio_of_means(a, b, other);
  EXPECT_NE(x.lo, z.lo);
  EXPECT_NEAR(x.lo, z.lo, 0.05 * x.estimate);  // 10,000 resamples: the seed moves the bounds little.
  EXPECT_LT(x.lo, x.estimate);
  EXPECT_GT(x.hi, x.estimate);
}

TEST(Bootstrap, BadInputIsNamed) {
  EXPECT_NE(test::error_of<Error>([] { bootstrap_ratio_of_means({1, 2}, {1}); }).find("pair up"), std::string::npos);
  EXPECT_NE(test::error_of<Error>([] { bootstrap_ratio_of_means({1, 2}, {1, 0}); }).find("denominator 1"), std::string::npos);
  EXPECT_NE(test::error_of<Error>([] { bootstrap_ratio_of_means({1, NAN}, {1, 1}); }).find("numerator value 1"),
            std::string::npos);
  EXPECT_NE(test::error_of<Error>([] { bootstrap_mean({}); }).find("no values"), std::string::npos);
  BootstrapOptions bad;
  bad.level = 1.0;
  EXPECT_NE(test::error_of<Error>([&] { bootstrap_mean({1, 2}, bad); }).find("level"), std::string::npos);
}

// Coverage: over 400 seeded data sets of 20 runs from known distributions, the 95 % interval
// holds the true value about 95 % of the time (the percentile bootstrap runs a little under its
// level at this size). Measured: printed below.
TEST(Bootstrap, CoversTheTrueValueNearItsLevel) {
  constexpr int kSets = 400, kRuns = 20;
  BootstrapOptions opt;
  opt.resamples = 2000;
  int mean_hits = 0, ratio_hits = 0;
  Rng rng(7, "coverage");
  for (int s = 0; s < kSets; ++s) {
    std::vector<double> x, num, den;
    for (int k = 0; k < kRuns; ++k) {
      x.push_back(rng.normal(5.0, 2.0));
      // Lognormal pairs whose means are exp(0.125) * 4 and exp(0.125) * 1: a true ratio of 4.
      den.push_back(std::exp(rng.normal(0.0, 0.5)));
      num.push_back(4.0 * std::exp(rng.normal(0.0, 0.5)));
    }
    opt.seed = static_cast<uint64_t>(s + 1);
    mean_hits += bootstrap_mean(x, opt).contains(5.0);
    ratio_hits += bootstrap_ratio_of_means(num, den, opt).contains(4.0);
  }
  const double mean_cov = static_cast<double>(mean_hits) / kSets, ratio_cov = static_cast<double>(ratio_hits) / kSets;
  std::printf("coverage of the 95 %% interval, %d runs: mean %.3f, ratio of means %.3f\n", kRuns, mean_cov, ratio_cov);
  EXPECT_GT(mean_cov, 0.90);
  EXPECT_LT(mean_cov, 0.99);
  EXPECT_GT(ratio_cov, 0.88);
  EXPECT_LT(ratio_cov, 0.99);
}

}  // namespace
}  // namespace fusionmap
