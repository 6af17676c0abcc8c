#pragma once
// Filter state layouts. Two models share one engine:
//  - Planar (the paper's state plus a gyro z-bias and a wheel slip coefficient):
//    x y yaw vx vy vyaw ax ay bgz slip
//  - Full3D (robot_localization's 15 states): x y z roll pitch yaw vx vy vz vroll vpitch vyaw ax ay az
// Positions and orientation are in the world frame (map, or odom for relative sources);
// velocities and accelerations are in base_link, as in robot_localization.
#include <Eigen/Core>
#include <array>
#include <limits>
#include <string_view>

namespace fusionmap::fusion {

/// robot_localization's 15-variable order, used by every sensor's `config` mask.
enum RlVar : int {
  kRlX, kRlY, kRlZ, kRlRoll, kRlPitch, kRlYaw, kRlVx, kRlVy, kRlVz, kRlVroll, kRlVpitch, kRlVyaw, kRlAx, kRlAy, kRlAz,
  kRlCount
};
inline constexpr std::array<std::string_view, kRlCount> kRlNames{
    "x", "y", "z", "roll", "pitch", "yaw", "vx", "vy", "vz", "vroll", "vpitch", "vyaw", "ax", "ay", "az"};

struct PlanarState {
  enum : int { kX, kY, kYaw, kVx, kVy, kVyaw, kAx, kAy, kGyroBias, kWheelSlip, kDim };
  static constexpr int kGyroBiasIndex = kGyroBias;
  /// Wheel slip per rad/s of yaw rate: in a turn the encoders read (1 + slip |vyaw|) times the true speed.
  static constexpr int kWheelSlipIndex = kWheelSlip;
  static constexpr std::array<int, 1> kAngles{kYaw};
  static constexpr std::array<std::string_view, kDim> kNames{"x",  "y",  "yaw", "vx",  "vy",
                                                             "vyaw", "ax", "ay", "bgz", "slip"};
  /// State index of a robot_localization variable, or -1 when the planar state has none.
  static constexpr int from_rl(int v) {
    constexpr std::array<int, kRlCount> map{kX, kY, -1, -1, -1, kYaw, kVx, kVy, -1, -1, -1, kVyaw, kAx, kAy, -1};
    return map[v];
  }
};

struct Full3DState {
  enum : int { kX, kY, kZ, kRoll, kPitch, kYaw, kVx, kVy, kVz, kVroll, kVpitch, kVyaw, kAx, kAy, kAz, kDim };
  static constexpr int kGyroBiasIndex = -1;
  static constexpr int kWheelSlipIndex = -1;
  static constexpr std::array<int, 3> kAngles{kRoll, kPitch, kYaw};
  static constexpr std::array<std::string_view, kDim> kNames{"x",  "y",  "z",     "roll",   "pitch", "yaw",
                                                             "vx", "vy", "vz",    "vroll",  "vpitch", "vyaw",
                                                             "ax", "ay", "az"};
  static constexpr int from_rl(int v) { return v; }
};

/// A Mahalanobis gate that never rejects (robot_localization's default threshold).
inline constexpr double kNoGate = std::numeric_limits<double>::infinity();

template <int N>
using Vec = Eigen::Matrix<double, N, 1>;
template <int N>
using Mat = Eigen::Matrix<double, N, N>;

/// P <- (P + P^T) / 2 in place. (Written as `P = 0.5 * (P + P.transpose())` Eigen would read
/// entries it has already overwritten: an aliasing bug that release builds do not detect.)
template <int N>
void symmetrize(Mat<N>& P) {
  for (int c = 0; c < N; ++c) {
    for (int r = c + 1; r < N; ++r) P(r, c) = P(c, r) = 0.5 * (P(r, c) + P(c, r));
  }
}

/// Measurements have at most this many components; their vectors live inside the measurement
/// (no heap). Larger sources are split, as robot_localization splits an IMU message into its
/// orientation, angular velocity and acceleration parts.
inline constexpr int kMaxMeasDim = 6;
using MeasVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxMeasDim, 1>;
using MeasMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxMeasDim, kMaxMeasDim>;
template <int N>
using MeasJac = Eigen::Matrix<double, Eigen::Dynamic, N, 0, kMaxMeasDim, N>;

}  // namespace fusionmap::fusion
