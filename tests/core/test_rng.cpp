#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.hpp"

namespace fusionmap {

TEST(Rng, SameSeedSameStream) {
  Rng a(42, "ips"), b(42, "ips");
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next_u64(), b.next_u64());
}

TEST(Rng, StreamsAndSeedsDiffer) {
  Rng a(42, "ips"), b(42, "imu"), c(43, "ips");
  int same_ab = 0, same_ac = 0;
  for (int i = 0; i < 1000; ++i) {
    const uint64_t x = a.next_u64();
    same_ab += x == b.next_u64();
    same_ac += x == c.next_u64();
  }
  EXPECT_EQ(same_ab, 0);
  EXPECT_EQ(same_ac, 0);
}

TEST(Rng, KnownFirstValuesPinTheAlgorithm) {
  // Pins the generator and the normal sampler: a change here silently changes every simulated
  // dataset, so it must be deliberate (values recorded from this implementation).
  Rng r(1);
  EXPECT_EQ(r.next_u64(), 2312103631333294758ULL);
  EXPECT_EQ(r.next_u64(), 8577403155483897535ULL);
  EXPECT_EQ(r.next_u64(), 7773481203680439003ULL);
  Rng n(1, "ips");
  EXPECT_DOUBLE_EQ(n.normal(), 0.61025169721928718);
}

TEST(Rng, NormalMomentsMatch) {
  Rng r(7, "normal");
  const int n = 200000;
  double s = 0, s2 = 0, s4 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    s += x;
    s2 += x * x;
    s4 += x * x * x * x;
  }
  const double mean = s / n, var = s2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(var, 1.0, 0.02);
  EXPECT_NEAR(s4 / n, 3.0, 0.1);  // Gaussian kurtosis.
}

TEST(Rng, UniformInUnitInterval) {
  Rng r(9);
  double mn = 1, mx = 0, s = 0;
  for (int i = 0; i < 100000; ++i) {
    const double u = r.uniform();
    mn = std::min(mn, u);
    mx = std::max(mx, u);
    s += u;
  }
  EXPECT_GE(mn, 0.0);
  EXPECT_LT(mx, 1.0);
  EXPECT_NEAR(s / 100000, 0.5, 0.005);
}

}  // namespace fusionmap
