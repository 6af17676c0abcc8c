#include "mapping/odometry_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "io/csv.hpp"
#include <fstream>
#include <map>

namespace fusionmap::mapping {

namespace {
/// 1 / the median stamp difference of poses[first ..].
double median_rate(const Trajectory& poses, std::size_t first) {
  std::vector<double> dt;
  for (std::size_t k = std::max<std::size_t>(first, 1); k < poses.size(); ++k) dt.push_back(poses[k].t - poses[k - 1].t);
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  return 1.0 / dt[dt.size() / 2];
}

void check_forward(const std::string& name, std::size_t k, double t, double t_prev) {
  if (!(t > t_prev)) {
    throw Error(fmt::format("{}: odometry pose {} (t = {:.6f}) is not after the previous one (t = {:.6f}); "
                            "the odometry must go forward in time",
                            name, k + 1, t, t_prev));
  }
}
}  // namespace

OdometrySource::OdometrySource(Trajectory poses, std::string name) : poses_(std::move(poses)), name_(std::move(name)) {
  if (poses_.size() < 2) throw Error(fmt::format("{}: the odometry needs at least 2 poses, it has {}", name_, poses_.size()));
  for (std::size_t k = 1; k < poses_.size(); ++k) check_forward(name_, k, poses_[k].t, poses_[k - 1].t);
  rate_hz_ = median_rate(poses_, 0);
}

void OdometrySource::append(const StampedPose& p, const Eigen::Matrix3d* covariance) {
  check_forward(name_, poses_.size(), p.t, poses_.back().t);
  poses_.push_back(p);
  if (covariance) {
    StampedCovariance c;
    c.t = p.t;
    c.cov = *covariance;
    cov_.push_back(c);
  }
  rate_hz_ = median_rate(poses_, poses_.size() > 50 ? poses_.size() - 50 : 0);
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

Eigen::Matrix3d OdometrySource::covariance_at(double t) const {
  auto it = std::lower_bound(cov_.begin(), cov_.end(), t, [](const StampedCovariance& c, double v) { return c.t < v; });
  if (it == cov_.end()) return cov_.back().cov;
  if (it != cov_.begin() && t - (it - 1)->t < it->t - t) --it;
  return it->cov;
}

std::vector<StampedCovariance> read_odometry_covariance(const std::string& path, bool required) {
  std::ifstream in(path);
  if (!in) throw Error(fmt::format("{}: cannot open", path));
  // The first five are required; rel_ok and the relative-motion six (fusionmap fuse writes them)
  // are read when the header has all of them.
  const std::vector<std::string> wanted{"t_s",           "std_x_m",        "std_y_m",           "std_yaw_rad",
                                        "cov_x_y_m2",    "rel_ok",         "rel_cov_x_x_m2", "rel_cov_x_y_m2",    "rel_cov_x_yaw_mrad",
                                        "rel_cov_y_y_m2", "rel_cov_y_yaw_mrad", "rel_cov_yaw_yaw_rad2"};
  constexpr std::size_t kRequired = 5;
  std::vector<int> col(wanted.size(), -1);
  std::vector<std::string_view> f;
  std::string line;
  int line_no = 0;
  bool header = false, relative = false;
  std::vector<StampedCovariance> out;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    split_fields(line, ',', f);
    if (!header) {
      header = true;
      for (std::size_t k = 0; k < f.size(); ++k) {
        for (std::size_t w = 0; w < wanted.size(); ++w) if (f[k] == wanted[w]) col[w] = static_cast<int>(k);
      }
      for (std::size_t w = 0; w < kRequired; ++w) {
        if (col[w] >= 0) continue;
        if (!required) return {};
        throw Error(fmt::format("{}: line {}: no column '{}' (expected the diagnostics CSV of fusionmap fuse)", path,
                                line_no, wanted[w]));
      }
      relative = std::all_of(col.begin() + kRequired, col.end(), [](int c) { return c >= 0; });
      continue;
    }
    double v[12];
    const std::size_t n = relative ? wanted.size() : kRequired;
    for (std::size_t w = 0; w < n; ++w) {
      if (col[w] >= static_cast<int>(f.size()) || !parse_double(f[col[w]], v[w])) {
        throw Error(fmt::format("{}: line {}: column '{}' is not a finite number", path, line_no, wanted[w]));
      }
    }
    if (!out.empty() && !(v[0] > out.back().t)) {
      throw Error(fmt::format("{}: line {}: t_s {} does not increase (previous {})", path, line_no, v[0], out.back().t));
    }
    StampedCovariance c;
    c.t = v[0];
    c.cov << v[1] * v[1], v[4], 0, v[4], v[2] * v[2], 0, 0, 0, v[3] * v[3];
    if (relative) {
      c.has_relative = v[5] == 1.0;
      c.rel_cov << v[6], v[7], v[8], v[7], v[9], v[10], v[8], v[10], v[11];
      if (c.has_relative && (c.rel_cov(0, 0) < 0 || c.rel_cov(1, 1) < 0 || c.rel_cov(2, 2) < 0)) {
        throw Error(fmt::format("{}: line {}: a relative-motion variance is negative", path, line_no));
      }
    }
    out.push_back(c);
  }
  if (required && out.empty()) throw Error(fmt::format("{}: no covariance rows", path));
  return out;
}

bool OdometrySource::has_relative_covariance() const {
  return std::any_of(cov_.begin(), cov_.end(), [](const StampedCovariance& c) { return c.has_relative; });
}

std::optional<Eigen::Matrix3d> OdometrySource::relative_covariance(double ta, double tb) const {
  if (!has_relative_covariance() || !(tb > ta) || ta < cov_.front().t || tb > cov_.back().t) return std::nullopt;
  // Row k covers the motion over (t_k-1, t_k]. Each covered part, a fraction of its row's, is
  // carried into a's frame as compose() carries it, and the parts are taken as independent.
  auto it = std::upper_bound(cov_.begin() + 1, cov_.end(), ta, [](double v, const StampedCovariance& c) { return v < c.t; });
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  Eigen::Isometry3d T_a_s = Eigen::Isometry3d::Identity();  // The part's start, in a's frame.
  for (double s = ta; it != cov_.end() && s < tb; ++it) {
    if (!it->has_relative) return std::nullopt;
    const double e = std::min(tb, it->t), t_prev = (it - 1)->t;
    const double fraction = (e - s) / (it->t - t_prev);
    const std::optional<Eigen::Isometry3d> Ts = pose_at(s, 1e9), Te = pose_at(e, 1e9);
    if (!Ts || !Te) return std::nullopt;
    const Eigen::Isometry3d T_s_e = Ts->inverse() * *Te;
    // c = compose(D, d): dc/dD = [1 0 -(R d)_y; 0 1 (R d)_x; 0 0 1], dc/dd = [R 0; 0 1].
    const double yaw_D = std::atan2(T_a_s.linear()(1, 0), T_a_s.linear()(0, 0));
    const Eigen::Matrix2d R = Eigen::Rotation2Dd(yaw_D).toRotationMatrix();
    const Eigen::Vector2d Rd = R * T_s_e.translation().head<2>();
    Eigen::Matrix3d J1 = Eigen::Matrix3d::Identity(), J2 = Eigen::Matrix3d::Identity();
    J1(0, 2) = -Rd.y();
    J1(1, 2) = Rd.x();
    J2.topLeftCorner<2, 2>() = R;
    S = J1 * S * J1.transpose() + J2 * (fraction * it->rel_cov) * J2.transpose();
    T_a_s = T_a_s * T_s_e;
    s = e;
  }
  return 0.5 * (S + S.transpose());
}

}  // namespace fusionmap::mapping
