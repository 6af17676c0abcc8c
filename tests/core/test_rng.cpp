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

TEST(Rng, NormalFromSixteenBitsIsTheQuantileTable) {
  // Known quantiles: the table's middle entries, its last one (p = 1 - 0.5 / 65536) and symmetry.
  // Values from Python's statistics.NormalDist().inv_cdf.
  EXPECT_NEAR(normal_from_u16(32768), 1.9124056e-5, 1e-11);  // Phi^-1(0.5 + 0.5 / 65536).
  EXPECT_NEAR(normal_from_u16(65535), 4.3249190, 1e-6);
  for (int i = 0; i < 65536; i += 97) EXPECT_EQ(normal_from_u16(i), -normal_from_u16(65535 - i));
  for (int i = 1; i < 65536; ++i) ASSERT_LT(normal_from_u16(i - 1), normal_from_u16(i)) << i;
  // Over all 2^16 entries (each equally likely): mean 0, variance and kurtosis of a standard
  // normal's quantiles (variance 0.999980, kurtosis 2.999125 by Python).
  double s2 = 0, s4 = 0;
  for (int i = 0; i < 65536; ++i) {
    const double x = normal_from_u16(i);
    s2 += x * x;
    s4 += x * x * x * x;
  }
  EXPECT_NEAR(s2 / 65536, 0.999980, 1e-5);
  EXPECT_NEAR(s4 / 65536, 2.999125, 1e-4);
}

}  // namespace fusionmap
