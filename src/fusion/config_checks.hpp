#pragma once
// Validation shared by the planar fusion config and the bag (3D) config, so that both refuse the
// same bad values with errors that name the file and the key.
#include <array>
#include <initializer_list>
#include <string>
#include <vector>

#include "core/yaml_reader.hpp"
#include "fusion/state.hpp"

namespace fusionmap::fusion {

/// Throws ConfigError naming `key[i]` unless `v` has `n` finite values, each >= 0 (> 0 when
/// !allow_zero).
void check_diagonal(const std::string& file, const std::string& key, const std::vector<double>& v, int n,
                    bool allow_zero);

/// A 15-state covariance as robot_localization takes it: 15 values (the diagonal) or the full
/// 15 x 15 matrix, row-major. Throws ConfigError naming the entry unless every value is finite,
/// the matrix is symmetric and positive semi-definite (positive definite when !allow_zero), and
/// each diagonal value is >= 0 (> 0 when !allow_zero).
void check_covariance(const std::string& file, const std::string& key, const std::vector<double>& v,
                      bool allow_zero);

/// The 15 x 15 matrix of a covariance that check_covariance accepted.
Mat<15> covariance_matrix(const std::vector<double>& v);

/// Throws ConfigError naming `key[i]` unless every value is finite.
void check_finite(const std::string& file, const std::string& key, const std::vector<double>& v);

/// Throws ConfigError naming `key` unless the mask selects only variables in `allowed`
/// (robot_localization order) and at least one of them.
void check_mask(const std::string& file, const std::string& key, const std::array<bool, kRlCount>& mask,
                std::initializer_list<int> allowed);

/// Reads `key` if present into `value`: a number > 0 in `unit`, or .inf.
void read_positive_or_inf(YamlReader& r, const std::string& key, double& value, const std::string& unit);

/// Reads `key` if present into `value`: a number of sigmas > 0, or .inf (robot_localization's
/// default: no gate).
void read_rejection_threshold(YamlReader& r, double& value, const std::string& key = "rejection_threshold");

/// Reads a 15-entry robot_localization mask from `key` (required when `required`).
void read_mask(YamlReader& r, const std::string& key, std::array<bool, kRlCount>& mask, bool required);

}  // namespace fusionmap::fusion
