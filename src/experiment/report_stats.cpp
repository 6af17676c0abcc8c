#include "experiment/report_stats.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace fusionmap::experiment {

Interval ratio_of(const Paired& p) { return bootstrap_ratio_of_means(p.num, p.den, BootstrapOptions{}); }

std::string ratio_text(const Paired& p, int digits) {
  if (p.size() == 0 || std::any_of(p.den.begin(), p.den.end(), [](double d) { return !(d > 0.0); })) return "-";
  return format_ratio(ratio_of(p), digits);
}

Interval mean_of(const std::vector<double>& v) { return bootstrap_mean(v, BootstrapOptions{}); }

namespace {
template <class F>
Paired rest_pairs(const PaperResults& r, const std::string& method, F f) {
  std::map<uint64_t, double> num, den;
  for (const RestRun& x : r.rest) {
    if (x.method == method) num[x.seed] = f(x);
    if (x.method == "proposed") den[x.seed] = f(x);
  }
  Paired p;
  for (const auto& [seed, a] : num) {
    const auto it = den.find(seed);
    if (it == den.end()) continue;
    p.num.push_back(a);
    p.den.push_back(it->second);
  }
  return p;
}
}  // namespace

Paired rest_std_pairs(const PaperResults& r, const std::string& method) {
  return rest_pairs(r, method, [](const RestRun& x) { return std::hypot(x.stats.std_m.x(), x.stats.std_m.y()); });
}

Paired rest_jump_pairs(const PaperResults& r, const std::string& method) {
  return rest_pairs(r, method, [](const RestRun& x) { return x.stats.max_jump_m; });
}

std::vector<std::string> trajectory_settings(const PaperResults& r) {
  std::vector<std::string> out;
  for (const TrajectoryRun& t : r.trajectory) {
    if (std::find(out.begin(), out.end(), t.setting) == out.end()) out.push_back(t.setting);
  }
  return out;
}

Paired ate_pairs(const PaperResults& r, const std::string& setting) {
  return paired(
      r.trajectory, [&](const TrajectoryRun& t) { return t.setting == setting; },
      [](const TrajectoryRun& t) { return t.base_ate_m; }, [](const TrajectoryRun& t) { return t.proposed_ate_m; });
}

Paired full_rate_ate_pairs(const PaperResults& r, const std::string& setting) {
  return paired(
      r.trajectory, [&](const TrajectoryRun& t) { return t.setting == setting && t.base_30hz_ate_m >= 0; },
      [](const TrajectoryRun& t) { return t.base_30hz_ate_m; }, [](const TrajectoryRun& t) { return t.proposed_ate_m; });
}

bool above(const Interval& i, double x) { return i.has_interval() ? i.lo > x : i.estimate > x; }
bool below(const Interval& i, double x) { return i.has_interval() ? i.hi < x : i.estimate < x; }

}  // namespace fusionmap::experiment
