#pragma once
// Errors raised by fusionmap's libraries. Library code reports bad input by throwing one of these;
// it never exits the process. The CLI catches them and prints the message.
#include <stdexcept>
#include <string>
#include <vector>

namespace fusionmap {

/// Any failure caused by input (files, configuration, data) rather than by a bug.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// Bad content at a known place in a file. The message reads "file:line: field 'name': why".
class ParseError : public Error {
 public:
  ParseError(const std::string& file, int line, const std::string& field, const std::string& why);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_;
  int line_;
  std::string field_;
};

/// A configuration key that is unknown, missing, malformed or out of range.
class ConfigError : public Error {
 public:
  ConfigError(const std::string& file, const std::string& key, const std::string& why);
  const std::string& key() const { return key_; }

 protected:
  /// A message already formatted (ConfigErrors).
  struct Formatted {};
  ConfigError(Formatted, const std::string& message, const std::string& key) : Error(message), key_(key) {}

 private:
  std::string key_;
};

/// Several configuration problems of one file, reported at once. key() is the first one's key;
/// the message lists every problem, one per line.
class ConfigErrors : public ConfigError {
 public:
  ConfigErrors(const std::string& file, const std::vector<ConfigError>& problems);
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

}  // namespace fusionmap
