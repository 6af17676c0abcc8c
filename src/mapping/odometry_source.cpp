#include "mapping/odometry_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "io/csv.hpp"
#include <fstream>
#include <map>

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

Eigen::Matrix3d OdometrySource::covariance_at(double t) const {
  auto it = std::lower_bound(cov_.begin(), cov_.end(), t, [](const StampedCovariance& c, double v) { return c.t < v; });
  if (it == cov_.end()) return cov_.back().cov;
  if (it != cov_.begin() && t - (it - 1)->t < it->t - t) --it;
  return it->cov;
}

std::vector<StampedCovariance> read_odometry_covariance(const std::string& path, bool required) {
  std::ifstream in(path);
  if (!in) throw Error(fmt::format("{}: cannot open", path));
  const std::vector<std::string> wanted{"t_s", "std_x_m", "std_y_m", "std_yaw_rad", "cov_x_y_m2"};
  std::vector<int> col(wanted.size(), -1);
  std::vector<std::string_view> f;
  std::string line;
  int line_no = 0;
  bool header = false;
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
      for (std::size_t w = 0; w < wanted.size(); ++w) {
        if (col[w] >= 0) continue;
        if (!required) return {};
        throw Error(fmt::format("{}: line {}: no column '{}' (expected the diagnostics CSV of fusionmap fuse)", path,
                                line_no, wanted[w]));
      }
      continue;
    }
    double v[5];
    for (std::size_t w = 0; w < wanted.size(); ++w) {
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
    out.push_back(c);
  }
  if (required && out.empty()) throw Error(fmt::format("{}: no covariance rows", path));
  return out;
}

}  // namespace fusionmap::mapping
