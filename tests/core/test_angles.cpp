#include <gtest/gtest.h>

#include "core/angles.hpp"

namespace fusionmap {

TEST(Angles, WrapIntoHalfOpenRange) {
  EXPECT_DOUBLE_EQ(wrap_angle(0.0), 0.0);
  EXPECT_NEAR(wrap_angle(3 * kPi), -kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(-3 * kPi), -kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(kPi), -kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(2 * kPi + 0.25), 0.25, 1e-12);
  EXPECT_NEAR(wrap_angle(-2 * kPi - 0.25), -0.25, 1e-12);
  for (double a = -50; a < 50; a += 0.37) {
    const double w = wrap_angle(a);
    EXPECT_GE(w, -kPi);
    EXPECT_LT(w, kPi);
    EXPECT_NEAR(std::remainder(a - w, 2 * kPi), 0.0, 1e-9);
  }
}

TEST(Angles, YawQuaternionRoundTrip) {
  for (double yaw = -3.1; yaw < 3.1; yaw += 0.1) EXPECT_NEAR(yaw_from_quat(quat_from_yaw(yaw)), yaw, 1e-12);
}

TEST(Angles, RpyRoundTrip) {
  const Eigen::Vector3d rpy(0.3, -0.4, 2.0);
  const Eigen::Vector3d back = rpy_from_quat(quat_from_rpy(rpy.x(), rpy.y(), rpy.z()));
  EXPECT_TRUE(back.isApprox(rpy, 1e-12)) << back.transpose();
}

}  // namespace fusionmap
