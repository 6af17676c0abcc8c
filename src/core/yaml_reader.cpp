#include "core/yaml_reader.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

namespace fusionmap {

YamlReader YamlReader::from_file(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error(fmt::format("{}: file not found", path));
  try {
    YAML::Node n = YAML::LoadFile(path);
    if (n.IsNull()) n = YAML::Node(YAML::NodeType::Map);
    if (!n.IsMap()) throw ConfigError(path, "<root>", "the file must hold a YAML map");
    return YamlReader(n, path, "");
  } catch (const YAML::Exception& e) {
    throw ParseError(path, e.mark.line + 1, "", fmt::format("YAML syntax error: {}", e.msg));
  }
}

YamlReader YamlReader::from_string(const std::string& text, const std::string& name) {
  try {
    YAML::Node n = YAML::Load(text);
    if (n.IsNull()) n = YAML::Node(YAML::NodeType::Map);
    if (!n.IsMap()) throw ConfigError(name, "<root>", "the text must hold a YAML map");
    return YamlReader(n, name, "");
  } catch (const YAML::Exception& e) {
    throw ParseError(name, e.mark.line + 1, "", fmt::format("YAML syntax error: {}", e.msg));
  }
}

YamlReader::YamlReader(YAML::Node node, std::string file, std::string prefix)
    : node_(std::move(node)), file_(std::move(file)), prefix_(std::move(prefix)) {}

bool YamlReader::has(const std::string& key) const { return node_.IsMap() && node_[key].IsDefined(); }

YamlReader YamlReader::child(const std::string& key) {
  used_.insert(key);
  if (!has(key)) return YamlReader(YAML::Node(YAML::NodeType::Map), file_, path(key));
  YAML::Node n = node_[key];
  if (n.IsNull()) n = YAML::Node(YAML::NodeType::Map);
  if (!n.IsMap()) throw error(key, "must be a map");
  return YamlReader(n, file_, path(key));
}

std::vector<YamlReader> YamlReader::sequence(const std::string& key) {
  used_.insert(key);
  std::vector<YamlReader> out;
  if (!has(key)) return out;
  const YAML::Node n = node_[key];
  if (!n.IsSequence()) throw error(key, "must be a list");
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsMap()) throw error(fmt::format("{}[{}]", key, i), "must be a map");
    out.emplace_back(n[i], file_, fmt::format("{}[{}]", path(key), i));
  }
  return out;
}

/// A map key as text. Keys that are lists or maps (YAML's "? " complex keys) name no option: an
/// error, not yaml-cpp's conversion exception (found by fuzz_yaml).
std::string YamlReader::key_text(const YAML::Node& key) const {
  if (!key.IsScalar()) throw error("<key>", "a key must be a plain name, not a list or a map");
  return key.Scalar();
}

std::vector<std::string> YamlReader::keys() const {
  std::vector<std::string> out;
  for (const auto& kv : node_) out.push_back(key_text(kv.first));
  return out;
}

std::vector<std::string> YamlReader::unread_keys() const {
  std::vector<std::string> out;
  for (const auto& kv : node_) {
    std::string k = key_text(kv.first);
    if (!used_.count(k)) out.push_back(std::move(k));
  }
  return out;
}

void YamlReader::finish() const {
  for (const auto& kv : node_) {
    const std::string k = key_text(kv.first);
    if (!used_.count(k)) throw error(k, "unknown key (misspelt, or not an option of this section)");
  }
}

namespace {
template <typename T>
T as_or_throw(const YamlReader& r, const std::string& key, const YAML::Node& n, const char* what) {
  if (!n.IsScalar()) throw r.error(key, fmt::format("must be {}", what));
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw r.error(key, fmt::format("must be {}, got '{}'", what, n.Scalar()));
  }
}
}  // namespace

void YamlReader::convert(const std::string& key, const YAML::Node& n, double& out) const {
  const double v = as_or_throw<double>(*this, key, n, "a number");
  if (!std::isfinite(v)) throw error(key, "must be finite");
  out = v;
}
void YamlReader::convert(const std::string& key, const YAML::Node& n, int& out) const {
  out = as_or_throw<int>(*this, key, n, "an integer");
}
void YamlReader::convert(const std::string& key, const YAML::Node& n, uint64_t& out) const {
  out = as_or_throw<uint64_t>(*this, key, n, "a non-negative integer");
}
void YamlReader::convert(const std::string& key, const YAML::Node& n, bool& out) const {
  out = as_or_throw<bool>(*this, key, n, "true or false");
}
void YamlReader::convert(const std::string& key, const YAML::Node& n, std::string& out) const {
  out = as_or_throw<std::string>(*this, key, n, "a string");
}
void YamlReader::convert(const std::string& key, const YAML::Node& n, std::vector<double>& out) const {
  if (!n.IsSequence()) throw error(key, "must be a list of numbers");
  out.clear();
  for (std::size_t i = 0; i < n.size(); ++i) {
    double v = 0;
    convert(fmt::format("{}[{}]", key, i), n[i], v);
    out.push_back(v);
  }
}
void YamlReader::convert(const std::string& key, const YAML::Node& n, std::vector<bool>& out) const {
  if (!n.IsSequence()) throw error(key, "must be a list of true/false");
  out.clear();
  for (std::size_t i = 0; i < n.size(); ++i) {
    bool v = false;
    convert(fmt::format("{}[{}]", key, i), n[i], v);
    out.push_back(v);
  }
}
void YamlReader::convert(const std::string& key, const YAML::Node& n, Eigen::Vector2d& out) const {
  std::vector<double> v;
  convert(key, n, v);
  if (v.size() != 2) throw error(key, fmt::format("must have 2 numbers, got {}", v.size()));
  out = {v[0], v[1]};
}
void YamlReader::convert(const std::string& key, const YAML::Node& n, Eigen::Vector3d& out) const {
  std::vector<double> v;
  convert(key, n, v);
  if (v.size() != 3) throw error(key, fmt::format("must have 3 numbers, got {}", v.size()));
  out = {v[0], v[1], v[2]};
}

}  // namespace fusionmap
