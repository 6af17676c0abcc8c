#pragma once
// Plots (gnuplot, PNG and SVG) and one self-contained HTML report per evaluation: the tables of
// every statistic and the plots embedded as data URIs, so the file works offline and alone.
#include <optional>
#include <string>
#include <vector>

#include "eval/metrics.hpp"
#include "eval/rpe.hpp"
#include "eval/stationary.hpp"

namespace fusionmap {

struct EstimateReport {
  std::string name;  ///< Label in tables and legends.
  AteResult ate;
  RpeResult rpe;
  std::vector<SegmentError> segments;
  std::optional<StationaryStats> stationary;
};

struct ReportFiles {
  std::vector<std::string> png;  ///< Plot images.
  std::vector<std::string> svg;
  std::string html;              ///< The report.
};

/// Writes plots/ and report.html under `out_dir`. Throws Error when gnuplot is missing or fails.
ReportFiles write_report(const std::string& out_dir, const std::string& title, const std::vector<EstimateReport>& est);

/// Runs gnuplot on `body` in `dir`, writing `<name>.<ext>` with the given terminal (the script is
/// kept beside it as `<name>.<ext>.gp`). Throws Error when gnuplot is missing or fails.
void run_gnuplot(const std::string& dir, const std::string& name, const std::string& body, const std::string& terminal,
                 const std::string& ext);

/// Base64 of a byte string (for data URIs).
std::string base64(const std::string& bytes);

}  // namespace fusionmap
