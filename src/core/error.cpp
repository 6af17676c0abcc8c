#include "core/error.hpp"

#include <fmt/format.h>

namespace fusionmap {

namespace {
std::string format_parse(const std::string& file, int line, const std::string& field, const std::string& why) {
  std::string where = line > 0 ? fmt::format("{}:{}", file, line) : file;
  if (field.empty()) return fmt::format("{}: {}", where, why);
  return fmt::format("{}: field '{}': {}", where, field, why);
}
}  // namespace

ParseError::ParseError(const std::string& file, int line, const std::string& field, const std::string& why)
    : Error(format_parse(file, line, field, why)), file_(file), line_(line), field_(field) {}

ConfigError::ConfigError(const std::string& file, const std::string& key, const std::string& why)
    : Error(fmt::format("{}: key '{}': {}", file, key, why)), key_(key) {}

namespace {
std::string format_problems(const std::string& file, const std::vector<ConfigError>& problems) {
  std::string out = fmt::format("{}: {} problems:", file, problems.size());
  for (const ConfigError& e : problems) out += fmt::format("\n  - {}", e.what());
  return out;
}
}  // namespace

ConfigErrors::ConfigErrors(const std::string& file, const std::vector<ConfigError>& problems)
    : ConfigError(Formatted{}, format_problems(file, problems), problems.empty() ? "" : problems.front().key()) {
  for (const ConfigError& e : problems) problems_.push_back(e.what());
}

}  // namespace fusionmap
