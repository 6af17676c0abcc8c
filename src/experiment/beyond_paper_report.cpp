// The rows beyond the paper: on every trajectory run, the proposed EKF's offline RTS smoother and
// the EKF on the raw beacon ranges; and the IPS stress runs (outage, then heavy multipath too).
#include "experiment/beyond_paper_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <vector>

#include "experiment/report_stats.hpp"
#include "sim/scenario.hpp"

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
  const MeanRange smooth = mean_range(r.trajectory, [](const TrajectoryRun& t) { return t.proposed_smoothed_ate_m; });
  const MeanRange ranges = mean_range(r.trajectory, [](const TrajectoryRun& t) { return t.proposed_ranges_ate_m; });
  const auto all = [](const TrajectoryRun&) { return true; };
  const auto filt = [](const TrajectoryRun& t) { return t.proposed_ate_m; };
  const Paired sm = paired(r.trajectory, all, [](const TrajectoryRun& t) { return t.proposed_smoothed_ate_m; }, filt);
  const Paired rg = paired(r.trajectory, all, [](const TrajectoryRun& t) { return t.proposed_ranges_ate_m; }, filt);
  s += fmt::format("| beyond: proposed, offline smoother, ATE over the four settings | | {} | {} of filtered | - |\n",
                   mm(smooth), ratio_text(sm, 2));
  s += fmt::format("| beyond: proposed, raw beacon ranges (tightly coupled), ATE over the four settings | | {} | {} of fixes | - |\n",
                   mm(ranges), ratio_text(rg, 2));
  for (const std::string& name : stress_names(r)) {
    const MeanRange b = stress_of(r, name, [](const StressRun& x) { return x.base_ate_m; });
    const MeanRange p = stress_of(r, name, [](const StressRun& x) { return x.proposed_ate_m; });
    const MeanRange ps = stress_of(r, name, [](const StressRun& x) { return x.proposed_smoothed_ate_m; });
    const MeanRange pr = stress_of(r, name, [](const StressRun& x) { return x.proposed_ranges_ate_m; });
    const Paired q = paired(
        r.stress, [&](const StressRun& x) { return x.name == name; }, [](const StressRun& x) { return x.base_ate_m; },
        [](const StressRun& x) { return x.proposed_ate_m; });
    s += fmt::format("| beyond: stress `{}`, ATE (proposed: filtered; smoothed; ranges) | {} | {}; {}; {} | {} | - |\n",
                     name, mm(b), mm(p), mm(ps), mm(pr), ratio_text(q));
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

std::string assumptions_html() {
  const Scenario sc;  // The defaults every built-in scenario starts from (scenarios/README.md).
  const WorldOptions& w = sc.world;
  std::string h = "<h2>Assumptions</h2>\n<ul>\n";
  h += fmt::format("<li>The room: {:.1f} x {:.1f} x {:.1f} m, {} wall beacons, {} pieces of furniture along the walls, "
                   "textured walls and floor (one wall bare), lit by ambient light and a point light under the ceiling.</li>\n",
                   w.room_size_m.x(), w.room_size_m.y(), w.room_size_m.z(), w.beacons.size(), w.furniture.size());
  h += fmt::format("<li>IPS: {:.0f} Hz mean, latency {:.0f} ms mean (reported) plus an unreported host delay, "
                   "range noise {:.1f} mm, temperature {:.0f} deg C off calibration, beacons surveyed to {:.0f} mm, "
                   "multipath on {:.0f} % of the fixes, dropout bursts at {:.0f} % of the emissions.</li>\n",
                   sc.ips.rate_hz, 1e3 * sc.ips.latency_mean_s, 1e3 * sc.ips.range_noise_m, sc.ips.temperature_offset_c,
                   1e3 * sc.ips.beacon_survey_std_m, 100 * sc.ips.outlier_prob, 100 * sc.ips.dropout_prob);
  h += fmt::format("<li>Wheels: {:.0f} Hz encoder counters, wheelbase {:.0f} % off nominal, slip {:.0f} % per rad/s "
                   "of yaw rate.</li>\n",
                   sc.wheels.rate_hz, 100 * (sc.wheels.wheelbase_scale - 1), 100 * sc.wheels.slip_per_radps);
  h += fmt::format("<li>IMU (the D435i's BMI055): gyro {:.0f} Hz, noise {:.1e} rad/s/sqrt(Hz), bias walk {:.1e}; "
                   "accelerometer {:.0f} Hz, noise {:.1e} m/s^2/sqrt(Hz); scale and axis errors per run.</li>\n",
                   sc.imu.gyro_rate_hz, sc.imu.gyro_noise_density, sc.imu.gyro_bias_rw, sc.imu.accel_rate_hz,
                   sc.imu.accel_noise_density);
  h += fmt::format("<li>Camera: 640 x 480 colour with aligned depth, rendered by ray casting at the rate each run "
                   "needs (1, 10 or 30 Hz); D435 depth error with subpixel {:.2f} px, exposure blur {:.0f} ms, colour "
                   "noise {:.1f} %, a factory calibration 0.5 % and 0.5 deg off.</li>\n",
                   sc.camera.depth_subpixel, 1e3 * sc.camera.exposure_s, 100 * sc.camera.rgb_noise_sigma);
  h += "<li>Rates: the base's VO at 1 Hz (the paper's computer), the fused output and the proposed mapper at 10 Hz. "
       "The paper settings start each seed up to 180 deg off the path's heading, unknown to the filter.</li>\n"
       "<li>Every random draw is seeded: the same seeds give the same figures.</li>\n</ul>\n";
  return h;
}

}  // namespace fusionmap::experiment
