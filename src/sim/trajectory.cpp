#include "sim/trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace fusionmap {

GroundTruth::GroundTruth(const Eigen::Vector3d& start, const std::vector<PathSegment>& path,
                         const MotionLimits& limits, double duration_s, const std::vector<PathSegment>& prefix)
    : duration_s_(duration_s) {
  if (!(duration_s > 0)) throw Error("ground truth: duration must be > 0");
  double t = 0.0, yaw = start.z();
  add_pieces(prefix, limits, t, yaw);
  while (t < duration_s) {
    const double pass_start = t;
    add_pieces(path, limits, t, yaw);
    if (t == pass_start) {  // An empty path, or one whose segments take no time: stand still.
      pieces_.push_back({PathSegment::Type::kWait, t, yaw, 0.0, duration_s - t, SmoothMove()});
      break;
    }
  }
  // Positions on a fine grid; queries refine from the nearest grid point below.
  const std::size_t n = static_cast<std::size_t>(std::ceil(duration_s / kTableDt)) + 2;
  xy_table_.resize(n);
  xy_table_[0] = start.head<2>();
  for (std::size_t k = 1; k < n; ++k) {
    xy_table_[k] = xy_table_[k - 1] + integrate((k - 1) * kTableDt, k * kTableDt);
  }
}

namespace {
/// A segment's move and, for an arc, its radius (kWait has no move).
SmoothMove segment_move(const PathSegment& s, const MotionLimits& limits, double& radius) {
  radius = 0.0;
  switch (s.type) {
    case PathSegment::Type::kStraight: return SmoothMove(s.length_m, limits.v_max_mps, limits.a_max_mps2);
    case PathSegment::Type::kTurn: return SmoothMove(s.angle_rad, limits.omega_max_radps, limits.alpha_max_radps2);
    case PathSegment::Type::kArc: {
      radius = s.radius_m > 0 ? s.radius_m : limits.v_max_mps / limits.omega_max_radps;
      const double w_max = std::min(limits.omega_max_radps, limits.v_max_mps / radius);
      const double alpha_max = std::min(limits.alpha_max_radps2, limits.a_max_mps2 / radius);
      return SmoothMove(s.angle_rad, w_max, alpha_max);
    }
    case PathSegment::Type::kWait: break;
  }
  return SmoothMove();
}
}  // namespace

double segment_duration(const PathSegment& s, const MotionLimits& limits) {
  double radius = 0.0;
  return s.type == PathSegment::Type::kWait ? s.duration_s : segment_move(s, limits, radius).duration();
}

void GroundTruth::add_pieces(const std::vector<PathSegment>& segments, const MotionLimits& limits, double& t,
                             double& yaw) {
  for (const auto& s : segments) {
    if (t >= duration_s_) return;
    Piece p{s.type, t, yaw, 0.0, 0.0, SmoothMove()};
    p.move = segment_move(s, limits, p.radius);
    p.length = segment_duration(s, limits);
    if (p.length <= 0) continue;
    pieces_.push_back(p);
    t += p.length;
    if (s.type == PathSegment::Type::kTurn || s.type == PathSegment::Type::kArc) yaw += s.angle_rad;
  }
}

const GroundTruth::Piece& GroundTruth::piece_at(double t) const {
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), t, [](double tt, const Piece& p) { return tt < p.t0; });
  if (it == pieces_.begin()) return pieces_.front();
  return *(it - 1);
}

void GroundTruth::rates(double t, double& v, double& yaw) const {
  const Piece& p = piece_at(t);
  const double tau = t - p.t0;
  v = 0.0;
  yaw = p.yaw0;
  switch (p.type) {
    case PathSegment::Type::kStraight:
      v = p.move.rate(tau);
      break;
    case PathSegment::Type::kTurn:
      yaw += p.move.position(tau);
      break;
    case PathSegment::Type::kArc:
      yaw += p.move.position(tau);
      v = p.radius * std::abs(p.move.rate(tau));
      break;
    case PathSegment::Type::kWait:
      break;
  }
}

Eigen::Vector2d GroundTruth::integrate(double t0, double t1) const {
  // Simpson's rule on [t0, t1] (|t1 - t0| <= 1 ms): error ~ h^5 * d4(v cos yaw), far below 1 nm.
  auto f = [this](double t) {
    double v, yaw;
    rates(t, v, yaw);
    return Eigen::Vector2d(v * std::cos(yaw), v * std::sin(yaw));
  };
  const double h = t1 - t0;
  return h / 6.0 * (f(t0) + 4.0 * f(0.5 * (t0 + t1)) + f(t1));
}

std::vector<double> GroundTruth::piece_end_times() const {
  std::vector<double> out;
  out.reserve(pieces_.size());
  for (const Piece& p : pieces_) out.push_back(p.t0 + p.length);
  return out;
}

KinematicState GroundTruth::at(double t) const {
  t = std::clamp(t, 0.0, duration_s_);
  KinematicState s;
  s.t = t;
  const std::size_t k = std::min(static_cast<std::size_t>(t / kTableDt), xy_table_.size() - 1);
  const Eigen::Vector2d xy = xy_table_[k] + integrate(k * kTableDt, t);
  s.x = xy.x();
  s.y = xy.y();
  rates(t, s.v, s.yaw);
  const Piece& p = piece_at(t);
  const double tau = t - p.t0;
  switch (p.type) {
    case PathSegment::Type::kStraight:
      s.a = p.move.accel(tau);
      break;
    case PathSegment::Type::kTurn:
      s.w = p.move.rate(tau);
      s.alpha = p.move.accel(tau);
      break;
    case PathSegment::Type::kArc: {
      s.w = p.move.rate(tau);
      s.alpha = p.move.accel(tau);
      const double sign = p.move.distance() < 0 ? -1.0 : 1.0;
      s.a = p.radius * sign * s.alpha;
      break;
    }
    case PathSegment::Type::kWait:
      break;
  }
  return s;
}

}  // namespace fusionmap
