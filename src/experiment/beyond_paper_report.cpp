// The rows beyond the paper: on every trajectory run, the proposed EKF's offline RTS smoother and
// the EKF on the raw beacon ranges; and the IPS stress runs (outage, then heavy multipath too).
#include "experiment/beyond_paper_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <vector>

namespace fusionmap::experiment {

namespace {

struct MeanRange {
  double mean = 0, min = 0, max = 0;
  std::size_t n = 0;
};
template <class Runs, class F>
MeanRange mean_range(const Runs& runs, F f) {
  MeanRange m;
  std::vector<double> v;
  for (const auto& x : runs) {
    if (const double y = f(x); y >= 0) v.push_back(y);
  }
  m.n = v.size();
  if (v.empty()) return m;
  m.min = *std::min_element(v.begin(), v.end());
  m.max = *std::max_element(v.begin(), v.end());
  for (double y : v) m.mean += y / static_cast<double>(v.size());
  return m;
}
std::string mm(const MeanRange& m) {
  if (m.n == 0) return "-";
  return m.n > 1 ? fmt::format("{:.1f} mm ({:.1f}-{:.1f})", 1e3 * m.mean, 1e3 * m.min, 1e3 * m.max)
                 : fmt::format("{:.1f} mm", 1e3 * m.mean);
}

template <class F>
MeanRange stress_of(const PaperResults& r, const std::string& name, F f) {
  std::vector<StressRun> runs;
  for (const StressRun& s : r.stress) {
    if (s.name == name) runs.push_back(s);
  }
  return mean_range(runs, f);
}

std::vector<std::string> stress_names(const PaperResults& r) {
  std::vector<std::string> out;
  for (const StressRun& s : r.stress) {
    if (std::find(out.begin(), out.end(), s.name) == out.end()) out.push_back(s.name);
  }
  return out;
}

}  // namespace

nlohmann::json stress_json(const PaperResults& r) {
  nlohmann::json j;
  j["duration_s"] = r.stress_duration_s;
  for (const StressRun& s : r.stress) {
    j["runs"].push_back({{"name", s.name}, {"description", s.description}, {"seed", s.seed},
                         {"base_ate_m", s.base_ate_m}, {"proposed_ate_m", s.proposed_ate_m},
                         {"proposed_smoothed_ate_m", s.proposed_smoothed_ate_m},
                         {"proposed_ranges_ate_m", s.proposed_ranges_ate_m}, {"ips_emissions", s.ips_emissions},
                         {"ips_dropped", s.ips_dropped}, {"ips_outliers", s.ips_outliers}});
  }
  return j;
}

std::string beyond_paper_rows(const PaperResults& r) {
  std::string s;
  const MeanRange filtered = mean_range(r.trajectory, [](const TrajectoryRun& t) { return t.proposed_ate_m; });
  const MeanRange smooth = mean_range(r.trajectory, [](const TrajectoryRun& t) { return t.proposed_smoothed_ate_m; });
  const MeanRange ranges = mean_range(r.trajectory, [](const TrajectoryRun& t) { return t.proposed_ranges_ate_m; });
  s += fmt::format("| beyond: proposed, offline smoother, ATE over the four settings | | {} | {:.2f}x of filtered | - |\n",
                   mm(smooth), smooth.mean / filtered.mean);
  s += fmt::format("| beyond: proposed, raw beacon ranges (tightly coupled), ATE over the four settings | | {} | {:.2f}x of fixes | - |\n",
                   mm(ranges), ranges.mean / filtered.mean);
  for (const std::string& name : stress_names(r)) {
    const MeanRange b = stress_of(r, name, [](const StressRun& x) { return x.base_ate_m; });
    const MeanRange p = stress_of(r, name, [](const StressRun& x) { return x.proposed_ate_m; });
    const MeanRange ps = stress_of(r, name, [](const StressRun& x) { return x.proposed_smoothed_ate_m; });
    const MeanRange pr = stress_of(r, name, [](const StressRun& x) { return x.proposed_ranges_ate_m; });
    s += fmt::format("| beyond: stress `{}`, ATE (proposed: filtered; smoothed; ranges) | {} | {}; {}; {} | {:.1f}x | - |\n",
                     name, mm(b), mm(p), mm(ps), mm(pr), b.mean / p.mean);
  }
  return s;
}

std::string beyond_paper_html(const PaperResults& r) {
  std::string h = "<h2>Beyond the paper</h2>\n<p>On every trajectory run of experiment 2: the proposed EKF's offline "
                  "RTS smoother (same model, both directions), and the EKF fusing the four raw beacon distances of each "
                  "emission (tightly coupled) instead of the device's position fix. And IPS trouble on the fast setting "
                  "(the <code>ips_outage</code> scenario):</p>\n<table><tr><th>run</th><th>seed</th><th>IPS emissions / "
                  "dropped / multipath</th><th>base</th><th>proposed</th><th>smoothed</th><th>ranges</th></tr>\n";
  for (const StressRun& s : r.stress) {
    h += fmt::format("<tr><td>{}: {}</td><td>{}</td><td>{} / {} / {}</td><td>{:.1f} mm</td><td>{:.1f} mm</td>"
                     "<td>{:.1f} mm</td><td>{:.1f} mm</td></tr>\n",
                     s.name, s.description, s.seed, s.ips_emissions, s.ips_dropped, s.ips_outliers, 1e3 * s.base_ate_m,
                     1e3 * s.proposed_ate_m, 1e3 * s.proposed_smoothed_ate_m, 1e3 * s.proposed_ranges_ate_m);
  }
  h += "</table>\n<table><tr><th>setting</th><th>seed</th><th>proposed</th><th>smoothed</th><th>ranges</th></tr>\n";
  for (const TrajectoryRun& t : r.trajectory) {
    h += fmt::format("<tr><td>{}</td><td>{}</td><td>{:.1f} mm</td><td>{:.1f} mm</td><td>{:.1f} mm</td></tr>\n", t.setting,
                     t.seed, 1e3 * t.proposed_ate_m, 1e3 * t.proposed_smoothed_ate_m, 1e3 * t.proposed_ranges_ate_m);
  }
  return h + "</table>\n";
}

}  // namespace fusionmap::experiment
