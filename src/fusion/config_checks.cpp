#include "fusion/config_checks.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace fusionmap::fusion {

void check_diagonal(const std::string& file, const std::string& key, const std::vector<double>& v, int n,
                    bool allow_zero) {
  if (static_cast<int>(v.size()) != n) {
    throw ConfigError(file, key, fmt::format("needs {} values (the state's diagonal), got {}", n, v.size()));
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i]) || v[i] < 0 || (!allow_zero && v[i] == 0)) {
      throw ConfigError(file, fmt::format("{}[{}]", key, i), allow_zero ? "must be finite and >= 0" : "must be finite and > 0");
    }
  }
}

void check_covariance(const std::string& file, const std::string& key, const std::vector<double>& v,
                      bool allow_zero) {
  if (v.size() != 15 && v.size() != 225) {
    throw ConfigError(file, key, fmt::format("needs 15 values (the diagonal) or 225 (the 15 x 15 matrix, row-major), "
                                             "got {}", v.size()));
  }
  if (v.size() == 15) {
    check_diagonal(file, key, v, 15, allow_zero);
    return;
  }
  check_finite(file, key, v);
  const Mat<15> M = covariance_matrix(v);
  for (int i = 0; i < 15; ++i) {
    if (M(i, i) < 0 || (!allow_zero && M(i, i) == 0)) {
      throw ConfigError(file, fmt::format("{}[{}]", key, 16 * i),
                        fmt::format("diagonal entry ({0}, {0}) is {1}: it must be {2} 0", i, M(i, i),
                                    allow_zero ? ">=" : ">"));
    }
    for (int j = i + 1; j < 15; ++j) {
      if (std::abs(M(i, j) - M(j, i)) > 1e-12 * std::max({1.0, std::abs(M(i, j)), std::abs(M(j, i))})) {
        throw ConfigError(file, fmt::format("{}[{}]", key, 15 * i + j),
                          fmt::format("entry ({0}, {1}) is {2} but ({1}, {0}) is {3}: a covariance is symmetric", i,
                                      j, M(i, j), M(j, i)));
      }
    }
  }
  const double lowest = Eigen::SelfAdjointEigenSolver<Mat<15>>(M, Eigen::EigenvaluesOnly).eigenvalues()(0);
  const double scale = M.diagonal().maxCoeff();
  if (lowest < -1e-12 * scale || (!allow_zero && !(lowest > 0))) {
    throw ConfigError(file, key,
                      fmt::format("its smallest eigenvalue is {:g}: a covariance must be positive {}", lowest,
                                  allow_zero ? "semi-definite" : "definite"));
  }
}

Mat<15> covariance_matrix(const std::vector<double>& v) {
  Mat<15> M = Mat<15>::Zero();
  if (v.size() == 15) {
    for (int i = 0; i < 15; ++i) M(i, i) = v[i];
  } else {
    for (int i = 0; i < 15; ++i)
      for (int j = 0; j < 15; ++j) M(i, j) = v[15 * i + j];
  }
  return M;
}

void check_finite(const std::string& file, const std::string& key, const std::vector<double>& v) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) throw ConfigError(file, fmt::format("{}[{}]", key, i), "must be finite");
  }
}

void check_mask(const std::string& file, const std::string& key, const std::array<bool, kRlCount>& mask,
                std::initializer_list<int> allowed) {
  bool any = false;
  for (int i = 0; i < kRlCount; ++i) {
    if (!mask[i]) continue;
    any = true;
    bool ok = false;
    for (int a : allowed) ok |= a == i;
    if (!ok) throw ConfigError(file, key, fmt::format("'{}' is not something this sensor measures", kRlNames[i]));
  }
  if (!any) throw ConfigError(file, key, "selects no variable: set enabled: false to leave the sensor out");
}

void read_positive_or_inf(YamlReader& r, const std::string& key, double& value, const std::string& unit) {
  if (!r.has(key)) return;
  std::string text;
  r.read(key, text);
  if (text == ".inf" || text == "inf" || text == ".Inf") {
    value = std::numeric_limits<double>::infinity();
    return;
  }
  r.read(key, value);
  if (!(value > 0) || !std::isfinite(value)) throw r.error(key, fmt::format("must be > 0 ({}) or .inf", unit));
}

void read_rejection_threshold(YamlReader& r, double& value, const std::string& key) {
  read_positive_or_inf(r, key, value, "sigmas");
}

void read_mask(YamlReader& r, const std::string& key, std::array<bool, kRlCount>& mask, bool required) {
  if (!r.has(key)) {
    if (required) throw r.error(key, "is required but missing");
    return;
  }
  std::vector<bool> v;
  r.read(key, v);
  if (v.size() != kRlCount) {
    throw r.error(key, fmt::format("must list 15 true/false values in robot_localization order "
                                   "(x y z roll pitch yaw vx vy vz vroll vpitch vyaw ax ay az), got {}",
                                   v.size()));
  }
  for (int i = 0; i < kRlCount; ++i) mask[i] = v[i];
}

}  // namespace fusionmap::fusion
