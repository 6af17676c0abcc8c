#pragma once
// Collects the problems of one parameter set, so that all of them are reported at once: each
// ConfigError names its key; more than one are thrown together as ConfigErrors.
#include <string>
#include <utility>
#include <vector>

#include "core/error.hpp"

namespace fusionmap {

class ConfigProblems {
 public:
  /// Runs f; a ConfigError it throws is kept (a ConfigErrors list goes on up as it is).
  template <class F>
  void attempt(F&& f) {
    try {
      f();
    } catch (const ConfigErrors&) {
      throw;  // Already a list: not nested.
    } catch (const ConfigError& e) {
      list_.push_back(e);
    }
  }
  void add(ConfigError e) { list_.push_back(std::move(e)); }
  bool empty() const { return list_.empty(); }
  /// Throws the one problem, or all of them as ConfigErrors(where, ...); nothing when none.
  void throw_if_any(const std::string& where) const {
    if (list_.size() == 1) throw list_.front();
    if (!list_.empty()) throw ConfigErrors(where, list_);
  }

 private:
  std::vector<ConfigError> list_;
};

}  // namespace fusionmap
