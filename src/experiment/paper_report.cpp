// The paper experiment's outputs: results.json (every figure, seeds, options, version, command),
// results.md (the table for a README) and report.html (self-contained, PNG plots embedded), each
// figure beside the paper's.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "eval/report.hpp"
#include "experiment/beyond_paper_report.hpp"
#include "experiment/mapping_time_report.hpp"
#include "experiment/paper_experiment.hpp"
#include "experiment/paper_figures.hpp"
#include "experiment/report_stats.hpp"
#include "experiment/verdicts.hpp"
#include "io/csv.hpp"
#include "io/trajectory_io.hpp"
#include "mapping/ply.hpp"

namespace fusionmap::experiment {

namespace fs = std::filesystem;

namespace {

struct Spread {
  double mean = 0, min = 0, max = 0;
  int n = 0;
};
Spread spread(const std::vector<double>& v) {
  Spread s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  for (double x : v) s.mean += x / v.size();
  return s;
}
std::string mm(const Spread& s, int digits = 1) {
  return s.n > 1 ? fmt::format("{:.{}f} mm ({:.{}f}-{:.{}f})", 1e3 * s.mean, digits, 1e3 * s.min, digits, 1e3 * s.max, digits)
                 : fmt::format("{:.{}f} mm", 1e3 * s.mean, digits);
}
std::string count(const Spread& s) {
  return s.n > 1 ? fmt::format("{:.0f} ({:.0f}-{:.0f})", s.mean, s.min, s.max) : fmt::format("{:.0f}", s.mean);
}

std::vector<std::string> settings(const PaperResults& r) { return trajectory_settings(r); }

template <class F>
Spread over(const PaperResults& r, const std::string& setting, F f) {
  std::vector<double> v;
  for (const TrajectoryRun& t : r.trajectory) {
    if (t.setting == setting) v.push_back(f(t));
  }
  return spread(v);
}

template <class F>
Spread over_density(const PaperResults& r, F f) {
  std::vector<double> v;
  for (const DensityRun& d : r.density) v.push_back(f(d));
  return spread(v);
}

nlohmann::json to_json(const PaperResults& r, const std::string& command) {
  nlohmann::json j;
  j["software"] = {{"name", "fusionmap"}, {"version", FUSIONMAP_VERSION}};
  j["command"] = command;
  j["options"] = {{"seeds", r.options.quick ? 1 : r.options.seeds}, {"density_seeds", r.density.size()},
                  {"first_seed", r.options.first_seed},
                  {"quick", r.options.quick}};
  j["methods"] = {{"base", "visual odometry with the gyro prior at 1 Hz; the mapper at its auto rate (1 Hz)"},
                  {"proposed", "EKF of IPS + wheels + IMU at 10 Hz; the mapper at its auto rate (10 Hz)"}};
  j["config"] = {{"fusion", "default_fusion_config() (config/fusion_reference.yaml)"},
                 {"mapper", "MapperOptions defaults (config/mapper.yaml)"},
                 {"ate_alignment", "none for both methods (the base's odometry starts at the true pose; the proposed is in the map frame)"}};
  nlohmann::json& rest = j["experiment_1_at_rest"];
  rest["duration_s"] = r.rest_duration_s;
  for (const RestRun& x : r.rest) {
    rest["runs"].push_back({{"method", x.method}, {"seed", x.seed},
                            {"std_x_m", x.stats.std_m.x()}, {"std_y_m", x.stats.std_m.y()},
                            {"peak_to_peak_x_m", x.stats.peak_to_peak_m.x()}, {"peak_to_peak_y_m", x.stats.peak_to_peak_m.y()},
                            {"largest_jump_m", x.stats.max_jump_m}, {"largest_jump_t_s", x.stats.max_jump_t}});
  }
  nlohmann::json& tr = j["experiment_2_trajectory"];
  tr["duration_s"] = r.trajectory_duration_s;
  tr["paper"] = {{"ate_ratio_min", kPaperRatioMin}, {"ate_ratio_max", kPaperRatioMax},
                 {"fastest_base_m", kPaperFastestBaseM}, {"fastest_proposed_m", kPaperFastestProposedM}};
  for (const TrajectoryRun& t : r.trajectory) {
    nlohmann::json e = {{"setting", t.setting}, {"v_mps", t.v_mps}, {"w_radps", t.w_radps}, {"seed", t.seed},
                        {"base_ate_m", t.base_ate_m}, {"proposed_ate_m", t.proposed_ate_m},
                        {"ratio", t.base_ate_m / t.proposed_ate_m}, {"base_vo_losses", t.base_losses}};
    if (t.base_30hz_ate_m >= 0) {
      e["base_30hz_ate_m"] = t.base_30hz_ate_m;
      e["base_30hz_vo_losses"] = t.base_30hz_losses;
      e["base_30hz_mapper_1hz_ate_m"] = t.base_30hz_map_ate_m;
      e["base_30hz_against_its_own_map_m"] = t.base_30hz_vs_own_map_m;
    }
    e["proposed_smoothed_ate_m"] = t.proposed_smoothed_ate_m;
    e["proposed_ranges_ate_m"] = t.proposed_ranges_ate_m;
    if (t.base_ate_se3_m >= 0 && t.proposed_ate_se3_m >= 0) {
      e["base_ate_se3_aligned_m"] = t.base_ate_se3_m;
      e["proposed_ate_se3_aligned_m"] = t.proposed_ate_se3_m;
    }
    if (t.base_map_ate_m >= 0) {
      e["base_mapper_ate_m"] = t.base_map_ate_m;
      e["proposed_mapper_ate_m"] = t.proposed_map_ate_m;
      e["base_vs_own_mapper_m"] = t.base_vs_own_map_m;
      e["proposed_vs_own_mapper_m"] = t.proposed_vs_own_map_m;
    }
    tr["runs"].push_back(e);
  }
  nlohmann::json& de = j["experiment_3_density"];
  de["scan_s"] = {r.scan_start_s, r.scan_end_s};
  de["late_scan_s"] = {r.late_scan_start_s, r.late_scan_end_s};
  de["paper_points"] = {{"base", kPaperBasePoints}, {"proposed", kPaperProposedPoints}};
  const auto method_json = [](const DensityMethod& m) {
    return nlohmann::json{{"nodes", m.nodes}, {"raw_points", m.raw_points}, {"points", m.points},
                          {"covered_1cm_cells", m.covered_cells}, {"distance_mean_m", m.mean_m},
                          {"distance_p95_m", m.p95_m}};
  };
  for (const DensityRun& d : r.density) {
    de["runs"].push_back({{"seed", d.seed}, {"base", method_json(d.base)}, {"proposed", method_json(d.proposed)},
                          {"proposed_thresholds_off", method_json(d.proposed_no_thresholds)},
                          {"base_thresholds_off", method_json(d.base_no_thresholds)},
                          {"late_window", {{"base", method_json(d.late_base)}, {"proposed", method_json(d.late_proposed)}}},
                          {"fused_heading_decided_s", d.heading_decided_s}});
  }
  j["experiment_4_mapping_time"] = mapping_time_json(r);
  for (const std::string& s : settings(r)) {
    const Interval i = ratio_of(ate_pairs(r, s));
    tr["ratio_of_means"][s] = {{"estimate", i.estimate}, {"lo", i.lo}, {"hi", i.hi}, {"seeds", i.n}};
  }
  j["verdicts"] = verdicts_json(paper_verdicts(r));
  j["statistics"] = "ratio of the methods' means over the seeds; 95 % percentile bootstrap interval, 10,000 paired "
                    "resamples of the seeds, seed 1";
  j["beyond_the_paper_stress"] = stress_json(r);
  j["wall_s"] = r.wall_s;
  return j;
}

/// "v 0.15 w 0.39" of a setting.
std::string setting_label(const PaperResults& r, const std::string& s) {
  const TrajectoryRun& t = *std::find_if(r.trajectory.begin(), r.trajectory.end(),
                                         [&](const TrajectoryRun& x) { return x.setting == s; });
  return fmt::format("v {:.2f} w {:.2f}", t.v_mps, t.w_radps);
}

/// One ATE row per setting for the runs where keep(t): base = fb(t), proposed = fp(t), their
/// ratio of means with its interval; `extra` adds to the base cell.
template <class Keep, class B, class P>
std::string ate_rows(const PaperResults& r, const std::string& what, Keep keep, B fb, P fp, const std::string& paper = "-") {
  std::string m;
  for (const std::string& s : settings(r)) {
    const Paired p = paired(r.trajectory, [&](const TrajectoryRun& t) { return t.setting == s && keep(t); }, fb, fp);
    if (p.size() == 0) continue;
    m += fmt::format("| ATE, {}{} | {} | {} | {} | {} |\n", setting_label(r, s), what, mm(spread(p.num)), mm(spread(p.den)),
                     ratio_text(p), paper);
  }
  return m;
}

/// The figures table: each figure of both methods over the seeds (mean, min-max) and their ratio
/// (ratio of means, 95 % bootstrap interval over seeds), beside the paper's.
std::string figures_table(const PaperResults& r) {
  std::string m = "| experiment | base (VO 1 Hz) | proposed (EKF 10 Hz) | ratio [95 % interval] | paper |\n|---|---|---|---|---|\n";
  const auto all = [](const TrajectoryRun&) { return true; };
  const auto mapped = [](const TrajectoryRun& t) { return t.base_map_ate_m >= 0; };
  m += ate_rows(r, "", all, [](const TrajectoryRun& t) { return t.base_ate_m; },
                [](const TrajectoryRun& t) { return t.proposed_ate_m; },
                fmt::format("ratio {:.0f}-{:.0f}x", kPaperRatioMin, kPaperRatioMax));
  m += ate_rows(r, ", SE(3)-aligned", [](const TrajectoryRun& t) { return t.base_ate_se3_m >= 0 && t.proposed_ate_se3_m >= 0; }, [](const TrajectoryRun& t) { return t.base_ate_se3_m; },
                [](const TrajectoryRun& t) { return t.proposed_ate_se3_m; });
  m += ate_rows(r, ", the paper's metric (odometry against its own mapper's final trajectory)", mapped,
                [](const TrajectoryRun& t) { return t.base_vs_own_map_m; },
                [](const TrajectoryRun& t) { return t.proposed_vs_own_map_m; });
  m += ate_rows(r, ", mapper's optimised trajectory", mapped, [](const TrajectoryRun& t) { return t.base_map_ate_m; },
                [](const TrajectoryRun& t) { return t.proposed_map_ate_m; });
  const auto full_rate = [](const TrajectoryRun& t) { return t.base_30hz_ate_m >= 0; };
  m += ate_rows(r, ", base VO at 30 Hz", full_rate, [](const TrajectoryRun& t) { return t.base_30hz_ate_m; },
                [](const TrajectoryRun& t) { return t.proposed_ate_m; });
  m += ate_rows(r, ", base VO at 30 Hz, its mapper at 1 Hz: the optimised trajectory (proposed: its mapper's)",
                [&](const TrajectoryRun& t) { return full_rate(t) && mapped(t); },
                [](const TrajectoryRun& t) { return t.base_30hz_map_ate_m; }, [](const TrajectoryRun& t) { return t.proposed_map_ate_m; });
  m += ate_rows(r, ", base VO at 30 Hz, the paper's metric", [&](const TrajectoryRun& t) { return full_rate(t) && mapped(t); },
                [](const TrajectoryRun& t) { return t.base_30hz_vs_own_map_m; },
                [](const TrajectoryRun& t) { return t.proposed_vs_own_map_m; });
  // Experiment 1.
  const Paired rest = rest_std_pairs(r);
  if (rest.size() > 0) {
    const Paired jumps = rest_jump_pairs(r), fx = rest_std_pairs(r, kBaseCameraEffects), fj = rest_jump_pairs(r, kBaseCameraEffects);
    m += fmt::format("| at rest, position std (x and y) | {} | {} | {} | the proposed steadier (Fig. 2) |\n",
                     mm(spread(rest.num), 2), mm(spread(rest.den), 2), ratio_text(rest, 2));
    m += fmt::format("| at rest, largest jump between estimates | {} | {} | {} | - |\n", mm(spread(jumps.num), 1),
                     mm(spread(jumps.den), 1), ratio_text(jumps, 2));
    if (fx.size() > 0) {
      m += fmt::format("| at rest, position std, the base's camera with gain steps, flicker and correlated depth error | {} | {} | {} | - |\n",
                       mm(spread(fx.num), 2), mm(spread(fx.den), 2), ratio_text(fx, 2));
      m += fmt::format("| at rest, largest jump, the same | {} | {} | {} | - |\n", mm(spread(fj.num), 1), mm(spread(fj.den), 1),
                       ratio_text(fj, 2));
    }
  }
  // Experiment 3: proposed over base.
  const auto density_row = [&](const std::string& what, auto f, const std::string& paper) {
    const Paired p = paired(r.density, [](const DensityRun&) { return true; }, [&](const DensityRun& d) { return f(d.proposed); },
                            [&](const DensityRun& d) { return f(d.base); });
    m += fmt::format("| {} | {} | {} | {} | {} |\n", what, count(spread(p.den)), count(spread(p.num)),
                     ratio_text(p, 2), paper);
  };
  if (!r.density.empty()) {
    density_row("map points, 2 s scan (1 cm voxels)", [](const DensityMethod& d) { return static_cast<double>(d.points); },
                fmt::format("{} vs {} ({:.2f}x)", kPaperBasePoints, kPaperProposedPoints, kPaperDensityRatio));
    density_row("map points before the voxel filter", [](const DensityMethod& d) { return static_cast<double>(d.raw_points); }, "-");
    density_row("map nodes", [](const DensityMethod& d) { return static_cast<double>(d.nodes); }, "-");
    density_row("covered 1 cm surface cells", [](const DensityMethod& d) { return static_cast<double>(d.covered_cells); }, "-");
    const auto pts = [](const DensityMethod& d) { return static_cast<double>(d.points); };
    const Paired off = paired(r.density, [](const DensityRun&) { return true; },
                              [&](const DensityRun& d) { return pts(d.proposed_no_thresholds); },
                              [&](const DensityRun& d) { return pts(d.base_no_thresholds); });
    m += fmt::format("| map points, both with the update thresholds off | {} | {} | {} | - |\n", count(spread(off.den)),
                     count(spread(off.num)), ratio_text(off, 2));
    const Paired late = paired(r.density, [](const DensityRun&) { return true; },
                               [&](const DensityRun& d) { return pts(d.late_proposed); },
                               [&](const DensityRun& d) { return pts(d.late_base); });
    m += fmt::format("| map points, the scan from {:.0f} to {:.0f} s (fused heading acquired) | {} | {} | {} | - |\n",
                     r.late_scan_start_s, r.late_scan_end_s, count(spread(late.den)), count(spread(late.num)),
                     ratio_text(late, 2));
  }
  m += mapping_time_rows(r);
  m += beyond_paper_rows(r);
  return m;
}

std::string results_markdown(const PaperResults& r) {
  return "# The paper's experiments, simulated\n\n## Verdicts\n\n" + verdicts_markdown(paper_verdicts(r)) +
         "\n## Figures\n\nEach figure: mean over the seeds (min-max). Each ratio: the ratio of the two means, with its 95 % "
         "percentile bootstrap interval over the seeds (10,000 paired resamples, seeded; with 5 seeds such an interval is "
         "known to run narrower than its level).\n\n" +
         figures_table(r);
}

/// Writes a gnuplot data file.
void data_file(const fs::path& p, const std::string& body) { write_text_file(p.string(), body); }

std::vector<std::string> plots(const PaperResults& r, const fs::path& dir) {
  std::vector<std::pair<std::string, std::string>> scripts;
  // Experiment 1: error over time, first seed.
  std::map<std::string, const RestRun*> first;
  for (const RestRun& x : r.rest) first.emplace(x.method, &x);
  for (const auto& [method, run] : first) {
    std::string d;
    for (std::size_t i = 0; i < run->t.size(); ++i) {
      d += fmt::format("{:.3f} {:.6f} {:.6f}\n", run->t[i], 1e3 * run->error_m[i].x(), 1e3 * run->error_m[i].y());
    }
    data_file(dir / fmt::format("rest_{}.dat", method), d);
  }
  for (int axis : {0, 1}) {
    const char* name = axis == 0 ? "X" : "Y";
    scripts.push_back({fmt::format("rest_{}", axis == 0 ? "x" : "y"),
                       fmt::format("set title 'At rest: position error in {0} (seed {1})'\nset xlabel 'time [s]'\n"
                                   "set ylabel 'error [mm]'\nset grid\nplot 'rest_base.dat' u 1:{2} w l lw 2 lc rgb '#3366cc' "
                                   "t 'base: visual odometry 1 Hz', 'rest_proposed.dat' u 1:{2} w l lw 2 lc rgb '#cc3333' t "
                                   "'proposed: EKF 10 Hz'",
                                   name, r.options.first_seed, axis + 2)});
  }
  // Experiment 2: trajectories of the fastest setting, first seed; ATE bars.
  for (const TrajectoryRun& t : r.trajectory) {
    if (t.setting != "paper_v030_w078" || t.seed != r.options.first_seed) continue;
    for (const auto& [name, tr] : {std::pair{"gt", &t.gt}, std::pair{"base", &t.base}, std::pair{"proposed", &t.proposed}}) {
      std::string d;
      for (const StampedPose& p : *tr) d += fmt::format("{:.4f} {:.4f}\n", p.p.x(), p.p.y());
      data_file(dir / fmt::format("traj_{}.dat", name), d);
    }
    scripts.push_back({"trajectory_fastest",
                       "set title 'Trajectories, v 0.3 m/s, w 0.78 rad/s'\nset xlabel 'x [m]'\nset ylabel 'y [m]'\n"
                       "set size ratio -1\nset grid\nplot 'traj_gt.dat' w l lw 3 lc rgb '#999999' t 'ground truth', "
                       "'traj_base.dat' w l lw 2 lc rgb '#3366cc' t 'base', 'traj_proposed.dat' w l lw 2 lc rgb '#cc3333' t 'proposed'"});
  }
  std::string bars;
  int k = 0;
  for (const std::string& s : settings(r)) {
    const Spread b = over(r, s, [](const TrajectoryRun& t) { return t.base_ate_m; });
    const Spread p = over(r, s, [](const TrajectoryRun& t) { return t.proposed_ate_m; });
    const TrajectoryRun& any = *std::find_if(r.trajectory.begin(), r.trajectory.end(),
                                             [&](const TrajectoryRun& t) { return t.setting == s; });
    const std::string name = fmt::format("v {:.2f} m/s, w {:.2f} rad/s", any.v_mps, any.w_radps);
    bars += fmt::format("{} \"{}\" {:.6f} {:.6f} {:.6f} {:.6f} {:.6f} {:.6f}\n", k++, name, 1e3 * b.mean, 1e3 * b.min,
                        1e3 * b.max, 1e3 * p.mean, 1e3 * p.min, 1e3 * p.max);
  }
  data_file(dir / "ate.dat", bars);
  scripts.push_back({"ate_bars",
                     "set title 'Mean ATE over seeds (bars: mean, whiskers: min-max)'\nset ylabel 'ATE [mm]'\nset logscale y\n"
                     "set grid y\nset boxwidth 0.35\nset style fill solid 0.6\nset xrange [-0.5:3.5]\n"
                     "plot 'ate.dat' u ($1-0.18):3:xtic(2) w boxes lc rgb '#3366cc' t 'base', '' u ($1-0.18):3:4:5 w yerr lc "
                     "rgb '#000000' notitle, '' u ($1+0.18):6 w boxes lc rgb '#cc3333' t 'proposed', '' u ($1+0.18):6:7:8 w "
                     "yerr lc rgb '#000000' notitle"});
  // Experiment 3: points and covered surface.
  const Spread bp = over_density(r, [](const DensityRun& d) { return static_cast<double>(d.base.points); });
  const Spread pp = over_density(r, [](const DensityRun& d) { return static_cast<double>(d.proposed.points); });
  const Spread bc = over_density(r, [](const DensityRun& d) { return static_cast<double>(d.base.covered_cells); });
  const Spread pc = over_density(r, [](const DensityRun& d) { return static_cast<double>(d.proposed.covered_cells); });
  data_file(dir / "density.dat", fmt::format("0 \"map points\" {:.0f} {:.0f} {} {}\n1 \"covered 1 cm cells\" {:.0f} {:.0f} 0 0\n",
                                             bp.mean, pp.mean, kPaperBasePoints, kPaperProposedPoints, bc.mean, pc.mean));
  scripts.push_back({"density",
                     "set title 'The 2 s scan at 0.2 rad/s: map points and covered surface (means over seeds)'\nset grid y\n"
                     "set boxwidth 0.2\nset style fill solid 0.6\nset xrange [-0.5:1.5]\nset yrange [0:*]\n"
                     "plot 'density.dat' u ($1-0.3):3:xtic(2) w boxes lc rgb '#3366cc' t 'base', '' u ($1-0.1):4 w boxes lc "
                     "rgb '#cc3333' t 'proposed', '' u ($1+0.1):($5>0?$5:1/0) w boxes lc rgb '#99bbee' t 'paper base', '' u "
                     "($1+0.3):($6>0?$6:1/0) w boxes lc rgb '#ee9999' t 'paper proposed'"});
  if (!r.mapping_time.empty()) scripts.push_back(mapping_time_plot(r, dir));
  std::vector<std::string> png;
  for (const auto& [name, body] : scripts) {
    run_gnuplot(dir.string(), name, body, "pngcairo size 1000,650 font 'sans,11'", "png");
    png.push_back((dir / (name + ".png")).string());
  }
  return png;
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// What the figures were computed from, under out/runs/ (the names results.json gives).
void write_runs(const PaperResults& r, const fs::path& out) {
  const fs::path runs = out / "runs";
  fs::create_directories(runs);
  for (const RestRun& x : r.rest) {
    write_tum((runs / fmt::format("rest_{}_seed{}_gt.tum", x.method, x.seed)).string(), x.gt);
    write_tum((runs / fmt::format("rest_{}_seed{}.tum", x.method, x.seed)).string(), x.est);
  }
  for (const TrajectoryRun& t : r.trajectory) {
    write_tum((runs / fmt::format("{}_seed{}_gt.tum", t.setting, t.seed)).string(), t.gt);
    write_tum((runs / fmt::format("{}_seed{}_base.tum", t.setting, t.seed)).string(), t.base);
    write_tum((runs / fmt::format("{}_seed{}_proposed.tum", t.setting, t.seed)).string(), t.proposed);
    if (!t.base_map.empty()) {
      write_tum((runs / fmt::format("{}_seed{}_base_mapper.tum", t.setting, t.seed)).string(), t.base_map);
      write_tum((runs / fmt::format("{}_seed{}_proposed_mapper.tum", t.setting, t.seed)).string(), t.proposed_map);
      write_tum((runs / fmt::format("{}_seed{}_base_mapper_odometry.tum", t.setting, t.seed)).string(), t.base_map_odometry);
      write_tum((runs / fmt::format("{}_seed{}_proposed_mapper_odometry.tum", t.setting, t.seed)).string(),
                t.proposed_map_odometry);
    }
    if (!t.base_30hz.empty()) write_tum((runs / fmt::format("{}_seed{}_base_30hz.tum", t.setting, t.seed)).string(), t.base_30hz);
    if (!t.base_30hz_map.empty()) {
      write_tum((runs / fmt::format("{}_seed{}_base_30hz_mapper.tum", t.setting, t.seed)).string(), t.base_30hz_map);
      write_tum((runs / fmt::format("{}_seed{}_base_30hz_mapper_odometry.tum", t.setting, t.seed)).string(),
                t.base_30hz_map_odometry);
    }
  }
  for (const DensityRun& d : r.density) {
    mapping::write_ply((runs / fmt::format("scan_seed{}_base.ply", d.seed)).string(), d.base_cloud);
    mapping::write_ply((runs / fmt::format("scan_seed{}_proposed.ply", d.seed)).string(), d.proposed_cloud);
    mapping::write_ply((runs / fmt::format("scan_seed{}_proposed_thresholds_off.ply", d.seed)).string(),
                       d.proposed_no_thresholds_cloud);
  }
}

}  // namespace

void write_paper_report(const PaperResults& r, const std::string& out_dir, const std::string& command) {
  if (!r.options.only.empty()) throw Error("paper report: it needs every group of runs, and these ran only some");
  const fs::path out(out_dir), dir = out / "plots";
  fs::create_directories(dir);
  write_runs(r, out);
  write_text_file((out / "results.json").string(), to_json(r, command).dump(2) + "\n");
  const std::string md = figures_table(r);
  write_text_file((out / "results.md").string(), results_markdown(r));
  const std::vector<std::string> png = plots(r, dir);
  std::string h =
      "<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>fusionmap: the paper's experiments</title>\n<style>"
      "body{font-family:sans-serif;margin:2em;color:#222;max-width:1100px}table{border-collapse:collapse;margin:1em 0}"
      "td,th{border:1px solid #bbb;padding:4px 8px}th{background:#eee}img{max-width:100%;border:1px solid #ddd}"
      "</style></head><body>\n<h1>The paper's experiments, simulated</h1>\n";
  h += fmt::format("<p>Base: visual odometry with the gyro prior at 1 Hz, the mapper at 1 Hz. Proposed: the EKF of IPS, "
                   "wheels and IMU at 10 Hz, the mapper at 10 Hz. {} seed(s) from {}; ATE: mean translation error without "
                   "alignment (the base's odometry starts at the true pose); the trajectory runs {:.0f} s, at rest {:.0f} s. Reproduce: <code>{}</code>. Took "
                   "{:.0f} s.</p>\n",
                   r.options.quick ? 1 : r.options.seeds, r.options.first_seed, r.trajectory_duration_s,
                   r.rest_duration_s, command, r.wall_s);
  h += "<h2>Verdicts</h2>\n<table><tr><th>experiment: the paper's claim</th><th>verdict</th><th>the figure that decides it "
       "(95 % bootstrap interval over seeds)</th><th>why</th></tr>\n";
  for (const Verdict& v : paper_verdicts(r)) {
    h += fmt::format("<tr><td>{}: {}</td><td><b>{}</b></td><td>{}</td><td>{}</td></tr>\n", v.experiment, v.claim,
                     to_string(v.outcome), v.figure, v.why);
  }
  h += "</table>\n";
  h += assumptions_html();
  h += "<h2>Summary</h2>\n<table><tr><th>experiment</th><th>base</th><th>proposed</th><th>ratio</th><th>paper</th></tr>\n";
  std::size_t pos = md.find('\n', md.find('\n') + 1) + 1;  // Past the header and rule.
  while (pos < md.size()) {
    const std::size_t end = md.find('\n', pos);
    std::string row = md.substr(pos, end - pos);
    std::string cells;
    std::size_t a = row.find('|') + 1;
    for (std::size_t b; (b = row.find('|', a)) != std::string::npos; a = b + 1) cells += "<td>" + row.substr(a, b - a) + "</td>";
    h += "<tr>" + cells + "</tr>\n";
    pos = end + 1;
  }
  h += "</table>\n<h2>Experiment 1: at rest</h2>\n<table><tr><th>method</th><th>seed</th><th>std x</th><th>std y</th>"
       "<th>peak-to-peak x</th><th>peak-to-peak y</th><th>largest jump</th></tr>\n";
  for (const RestRun& x : r.rest) {
    h += fmt::format("<tr><td>{}</td><td>{}</td><td>{:.2f} mm</td><td>{:.2f} mm</td><td>{:.2f} mm</td><td>{:.2f} mm</td>"
                     "<td>{:.2f} mm at {:.1f} s</td></tr>\n",
                     x.method, x.seed, 1e3 * x.stats.std_m.x(), 1e3 * x.stats.std_m.y(), 1e3 * x.stats.peak_to_peak_m.x(),
                     1e3 * x.stats.peak_to_peak_m.y(), 1e3 * x.stats.max_jump_m, x.stats.max_jump_t);
  }
  h += "</table>\n<h2>Experiment 2: trajectory error</h2>\n<table><tr><th>setting</th><th>seed</th><th>base ATE</th>"
       "<th>proposed ATE</th><th>ratio</th><th>SE(3)-aligned, base / proposed</th><th>against its own map (the paper's "
       "metric), base / proposed</th><th>base VO losses</th><th>base VO at 30 Hz</th><th>base, mapper</th>"
       "<th>proposed, mapper</th></tr>\n";
  for (const TrajectoryRun& t : r.trajectory) {
    h += fmt::format("<tr><td>{}</td><td>{}</td><td>{:.1f} mm</td><td>{:.1f} mm</td><td>{:.1f}x</td><td>{}</td>"
                     "<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                     t.setting, t.seed, 1e3 * t.base_ate_m, 1e3 * t.proposed_ate_m, t.base_ate_m / t.proposed_ate_m,
                     t.base_ate_se3_m >= 0 && t.proposed_ate_se3_m >= 0
                         ? fmt::format("{:.1f} / {:.1f} mm", 1e3 * t.base_ate_se3_m, 1e3 * t.proposed_ate_se3_m)
                         : "- (a straight path)",
                     t.base_vs_own_map_m >= 0
                         ? fmt::format("{:.1f} / {:.1f} mm", 1e3 * t.base_vs_own_map_m, 1e3 * t.proposed_vs_own_map_m)
                         : "-",
                     t.base_losses,
                     t.base_30hz_ate_m >= 0 ? fmt::format("{:.1f} mm ({} losses), its 1 Hz mapper {:.1f} mm", 1e3 * t.base_30hz_ate_m,
                                                          t.base_30hz_losses, 1e3 * t.base_30hz_map_ate_m)
                                            : "-",
                     t.base_map_ate_m >= 0 ? fmt::format("{:.1f} mm", 1e3 * t.base_map_ate_m) : "-",
                     t.proposed_map_ate_m >= 0 ? fmt::format("{:.1f} mm", 1e3 * t.proposed_map_ate_m) : "-");
  }
  h += "</table><p>Every run also runs the mapper for both methods (the camera at 10 Hz; only the frames that "
       "become map nodes, and the 1 Hz ones the base's VO reads, are rendered), and the base's visual odometry also runs at the camera's full 30 Hz (every frame "
       "rendered) with its mapper at 1 Hz, which our VO keeps up with on this machine, so that the 1 Hz base is not mistaken for the best visual odometry can do.</p>\n"
       "<h2>Experiment 3: map density, the 2 s scan at 0.2 rad/s</h2>\n<table><tr><th>seed</th><th>method</th><th>nodes"
       "</th><th>points (decimated, 1 cm voxel)</th><th>covered 1 cm cells</th><th>distance to the truth, mean / p95"
       "</th></tr>\n";
  for (const DensityRun& d : r.density) {
    const std::string late = fmt::format("{:.0f}-{:.0f} s", r.late_scan_start_s, r.late_scan_end_s);
    for (const auto& [name, m] : {std::pair{std::string("base"), &d.base}, std::pair{std::string("proposed"), &d.proposed},
                                  std::pair{std::string("base, thresholds 0"), &d.base_no_thresholds},
                                  std::pair{std::string("proposed, thresholds 0"), &d.proposed_no_thresholds},
                                  std::pair{"base, " + late, &d.late_base}, std::pair{"proposed, " + late, &d.late_proposed}}) {
      h += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.1f} / {:.1f} mm</td></tr>\n",
                       d.seed, name, m->nodes, m->points, m->covered_cells, 1e3 * m->mean_m, 1e3 * m->p95_m);
    }
  }
  h += "</table>\n" + mapping_time_html(r) + beyond_paper_html(r);
  if (!r.views.empty()) {
    h += "<h2>3D maps</h2>\n<p>The coloured cloud at the optimised poses, the ground truth (grey) and the optimised "
         "trajectory (red), and the occupancy grid on the floor (black: occupied, light: free).</p>\n";
    h += viewer::viewer_fragment(r.views);
  }
  h += "<h2>Plots</h2>\n";
  for (const std::string& p : png) {
    h += fmt::format("<img alt='{}' src='data:image/png;base64,{}'>\n", fs::path(p).stem().string(), base64(read_bytes(p)));
  }
  h += "</body></html>\n";
  write_text_file((out / "report.html").string(), h);
}

}  // namespace fusionmap::experiment
