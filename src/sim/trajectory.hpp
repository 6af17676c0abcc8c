#pragma once
// Continuous-time ground truth of a differential-drive robot following a path of segments with
// smooth velocity profiles. Yaw, velocities and accelerations are closed-form; x and y are
// integrated with Simpson's rule on a 1 ms grid and refined to any query time, so `at(t)` is
// defined for every t and the robot never jumps.
#include <Eigen/Core>
#include <vector>

#include "sim/motion_profile.hpp"

namespace fusionmap {

struct MotionLimits {
  double v_max_mps = 0.3;          ///< Linear speed limit, m/s.
  double omega_max_radps = 0.78;   ///< Yaw rate limit, rad/s.
  double a_max_mps2 = 0.4;         ///< Linear acceleration limit, m/s^2.
  double alpha_max_radps2 = 1.2;   ///< Yaw acceleration limit, rad/s^2.
};

struct PathSegment {
  enum class Type { kStraight, kTurn, kArc, kWait };
  Type type = Type::kWait;
  double length_m = 0.0;    ///< kStraight: signed distance along x of base_link.
  double angle_rad = 0.0;   ///< kTurn / kArc: signed heading change (positive = left).
  double radius_m = 0.0;    ///< kArc: turn radius; 0 = v_max / omega_max, so both limits are reached together.
  double duration_s = 0.0;  ///< kWait: time at rest.
};

/// How long a segment takes under the limits, s (a rest-to-rest move).
double segment_duration(const PathSegment& s, const MotionLimits& limits);

/// The robot's motion at one instant. Body frame = base_link (x forward, y left).
struct KinematicState {
  double t = 0.0;
  double x = 0.0, y = 0.0, yaw = 0.0;  ///< Pose of base_link in map (yaw unwrapped).
  double v = 0.0;       ///< Forward speed, m/s (lateral speed is 0 for a differential drive).
  double w = 0.0;       ///< Yaw rate, rad/s.
  double a = 0.0;       ///< dv/dt, m/s^2.
  double alpha = 0.0;   ///< dw/dt, rad/s^2.
  double ax_body() const { return a; }       ///< Acceleration of base_link along its x, m/s^2.
  double ay_body() const { return v * w; }   ///< Centripetal acceleration along base_link y, m/s^2.
};

class GroundTruth {
 public:
  /// `prefix` runs once, then `path` is repeated until `duration_s` is covered. start = (x, y, yaw).
  GroundTruth(const Eigen::Vector3d& start, const std::vector<PathSegment>& path, const MotionLimits& limits,
              double duration_s, const std::vector<PathSegment>& prefix = {});

  double duration() const { return duration_s_; }
  KinematicState at(double t) const;
  /// The time each piece (prefix segments, then the path's, repeated) ends, in order. Every piece
  /// is a rest-to-rest move, so the robot is at rest at each of these times. Segments that take
  /// no time have no piece.
  std::vector<double> piece_end_times() const;

 private:
  struct Piece {
    PathSegment::Type type;
    double t0 = 0.0;
    double yaw0 = 0.0;
    double radius = 0.0;
    double length = 0.0;
    SmoothMove move;
  };
  /// Appends the pieces of `segments` from time t and heading yaw, up to duration_s_.
  void add_pieces(const std::vector<PathSegment>& segments, const MotionLimits& limits, double& t, double& yaw);
  const Piece& piece_at(double t) const;
  void rates(double t, double& v, double& yaw) const;
  Eigen::Vector2d integrate(double t0, double t1) const;

  double duration_s_;
  std::vector<Piece> pieces_;
  std::vector<Eigen::Vector2d> xy_table_;
  static constexpr double kTableDt = 1e-3;
};

}  // namespace fusionmap
