#include "mapping/odometry_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace fusionmap::mapping {

OdometrySource::OdometrySource(Trajectory poses, std::string name) : poses_(std::move(poses)), name_(std::move(name)) {
  if (poses_.size() < 2) throw Error(fmt::format("{}: the odometry needs at least 2 poses, it has {}", name_, poses_.size()));
  std::vector<double> dt;
  dt.reserve(poses_.size() - 1);
  for (std::size_t k = 1; k < poses_.size(); ++k) {
    if (!(poses_[k].t > poses_[k - 1].t)) {
      throw Error(fmt::format("{}: odometry pose {} (t = {:.6f}) is not after the previous one (t = {:.6f}); "
                              "the odometry must go forward in time",
                              name_, k + 1, poses_[k].t, poses_[k - 1].t));
    }
    dt.push_back(poses_[k].t - poses_[k - 1].t);
  }
  std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
  rate_hz_ = 1.0 / dt[dt.size() / 2];
}

std::optional<Eigen::Isometry3d> OdometrySource::pose_at(double t, double max_gap_s) const {
  if (t < poses_.front().t - max_gap_s || t > poses_.back().t + max_gap_s) return std::nullopt;
  const auto it = std::lower_bound(poses_.begin(), poses_.end(), t,
                                   [](const StampedPose& p, double v) { return p.t < v; });
  if (it == poses_.begin()) return poses_.front().T();
  if (it == poses_.end()) return poses_.back().T();
  const StampedPose& a = *(it - 1);
  const StampedPose& b = *it;
  if (std::min(t - a.t, b.t - t) > max_gap_s) return std::nullopt;
  const double s = (t - a.t) / (b.t - a.t);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = (1 - s) * a.p + s * b.p;
  T.linear() = a.q.normalized().slerp(s, b.q.normalized()).toRotationMatrix();
  return T;
}

}  // namespace fusionmap::mapping
