#include "io/vo_file.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "core/error.hpp"
#include "io/csv.hpp"

namespace fusionmap {

const std::vector<std::string>& vo_csv_columns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> c{"t_s", "status", "features", "matches", "inliers", "rmse_px", "keyframe", "new_keyframe"};
    for (int i = 0; i < 6; ++i) {
      for (int j = i; j < 6; ++j) c.push_back(fmt::format("cov_{}{}", i, j));
    }
    return c;
  }();
  return columns;
}

std::string vo_csv_path(const std::string& tum_path) {
  return std::filesystem::path(tum_path).replace_extension(".csv").string();
}

std::vector<double> read_vo_chain_starts(const std::string& tum_path) {
  const std::string path = vo_csv_path(tum_path);
  std::vector<double> starts;
  if (!std::filesystem::exists(path)) return starts;
  CsvReader r(path, vo_csv_columns());
  bool broken = false, any_tracked = false;
  double previous = -1e300;
  while (r.next()) {
    const double t = r.number(0);
    check_time_order(t, previous, true, r, 0);
    previous = t;
    const std::string_view status = r.text(1);
    const int64_t new_keyframe = r.integer(7);
    if (new_keyframe != 0 && new_keyframe != 1) throw r.error(7, "new_keyframe must be 0 or 1");
    if (status == "lost") {
      // A lost frame that became the keyframe sits at a dead-reckoned pose (losses before the
      // first pose break nothing); a lost frame that did not leaves the chain intact.
      broken = broken || (any_tracked && new_keyframe == 1);
    } else if (status == "tracked" || status == "initialised") {
      if (broken) starts.push_back(t);
      broken = false;
      any_tracked = true;
    } else {
      throw r.error(1, fmt::format("unknown status '{}' (expected initialised, tracked or lost)", status));
    }
  }
  return starts;
}

}  // namespace fusionmap
