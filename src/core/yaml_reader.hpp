#pragma once
// Strict YAML access for configuration structs. Every key read is recorded; finish() then
// rejects any key that was never read, so a misspelt option is an error naming it, not a
// silently ignored setting. Errors name the file and the full key path ("ips.rate_hz").
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <set>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace fusionmap {

class YamlReader {
 public:
  /// Parses a file; a missing or unparseable file is an Error naming it.
  static YamlReader from_file(const std::string& path);
  /// Parses text (for tests and embedded defaults); `name` stands in for the file name in errors.
  static YamlReader from_string(const std::string& text, const std::string& name);

  YamlReader(YAML::Node node, std::string file, std::string prefix);

  bool has(const std::string& key) const;
  /// Reads an optional key into `value`; leaves it untouched when the key is absent.
  template <typename T>
  void read(const std::string& key, T& value);
  /// Reads a key that must be present.
  template <typename T>
  void require(const std::string& key, T& value);

  /// A nested map. The child's keys are checked by its own finish().
  YamlReader child(const std::string& key);
  /// The elements of a sequence of maps (for lists of segments, beacons...).
  std::vector<YamlReader> sequence(const std::string& key);
  /// All keys of this map, in file order (for maps whose keys are names, such as sensors).
  std::vector<std::string> keys() const;

  /// Throws ConfigError for the first key of this map that no read/require/child call asked for.
  void finish() const;
  /// Every key of this map that no read/require/child call asked for, in file order.
  std::vector<std::string> unread_keys() const;

  const std::string& file() const { return file_; }
  std::string path(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  /// A ConfigError about `key` of this map.
  [[nodiscard]] ConfigError error(const std::string& key, const std::string& why) const {
    return ConfigError(file_, path(key), why);
  }

 private:
  std::string key_text(const YAML::Node& key) const;
  void convert(const std::string& key, const YAML::Node& n, double& out) const;
  void convert(const std::string& key, const YAML::Node& n, int& out) const;
  void convert(const std::string& key, const YAML::Node& n, uint64_t& out) const;
  void convert(const std::string& key, const YAML::Node& n, bool& out) const;
  void convert(const std::string& key, const YAML::Node& n, std::string& out) const;
  void convert(const std::string& key, const YAML::Node& n, std::vector<double>& out) const;
  void convert(const std::string& key, const YAML::Node& n, std::vector<bool>& out) const;
  void convert(const std::string& key, const YAML::Node& n, Eigen::Vector2d& out) const;
  void convert(const std::string& key, const YAML::Node& n, Eigen::Vector3d& out) const;
  /// The value as it is, for keys that are accepted whatever their type.
  void convert(const std::string&, const YAML::Node& n, YAML::Node& out) const { out = n; }

  YAML::Node node_;
  std::string file_;
  std::string prefix_;
  std::set<std::string> used_;
};

template <typename T>
void YamlReader::read(const std::string& key, T& value) {
  used_.insert(key);
  if (!has(key)) return;
  convert(key, node_[key], value);
}

template <typename T>
void YamlReader::require(const std::string& key, T& value) {
  if (!has(key)) throw error(key, "is required but missing");
  read(key, value);
}

}  // namespace fusionmap
