// Experiment 4's part of the report: the time each method took to map the room, per run and on
// average, beside the paper's 158 s and 110.4 s, with the intervention model's parameters.
#include "experiment/mapping_time_report.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "experiment/report_stats.hpp"
#include "io/csv.hpp"

namespace fusionmap::experiment {

namespace {

std::vector<const MappingTimeRun*> runs_of(const PaperResults& r, const std::string& method) {
  std::vector<const MappingTimeRun*> out;
  for (const MappingTimeRun& m : r.mapping_time) {
    if (m.method == method) out.push_back(&m);
  }
  return out;
}

/// The runs' time to a share of the surface: "mean (min-max) s" over the runs that reached it;
/// a run that never did is reported as such ("not within N laps", with its share at the end),
/// never as a time.
template <class Time, class Done, class End>
std::string times(const std::vector<const MappingTimeRun*>& runs, Time time, Done done, End end, int laps) {
  if (runs.empty()) return "-";
  std::vector<double> t;
  double end_lo = 1e300, end_hi = 0;
  for (const MappingTimeRun* m : runs) {
    if (done(*m)) {
      t.push_back(time(*m));
    } else {
      end_lo = std::min(end_lo, end(*m));
      end_hi = std::max(end_hi, end(*m));
    }
  }
  const auto share = [&] {
    return end_lo == end_hi ? fmt::format("{:.1f} %", 100 * end_lo) : fmt::format("{:.1f}-{:.1f} %", 100 * end_lo, 100 * end_hi);
  };
  const std::string within = laps == 1 ? "one lap" : fmt::format("{} laps", laps);
  if (t.empty()) return fmt::format("not within {} ({} at the end)", within, share());
  const double lo = *std::min_element(t.begin(), t.end()), hi = *std::max_element(t.begin(), t.end());
  double mean = 0;
  for (double x : t) mean += x / static_cast<double>(t.size());
  std::string s = t.size() > 1 ? fmt::format("{:.1f} s ({:.1f}-{:.1f})", mean, lo, hi) : fmt::format("{:.1f} s", mean);
  if (t.size() < runs.size()) {
    s += fmt::format(" on {} of {} seeds; not within {} on the others ({} at the end)", t.size(), runs.size(), within, share());
  }
  return s;
}

/// Base over proposed time, by seed: the ratio of means with its interval when every run of both
/// reached it; "over X" (the base's time driven as a lower bound) when only the proposed did.
template <class Time, class Done>
std::string time_ratio(const std::vector<const MappingTimeRun*>& base, const std::vector<const MappingTimeRun*>& proposed,
                       Time time, Done done) {
  Paired p;
  bool base_all = true;
  for (const MappingTimeRun* b : base) {
    for (const MappingTimeRun* q : proposed) {
      if (q->seed != b->seed) continue;
      if (!done(*q)) return "-";
      base_all = base_all && done(*b);
      p.num.push_back(done(*b) ? time(*b) : b->simulated_s);
      p.den.push_back(time(*q));
    }
  }
  if (p.size() == 0) return "-";
  const std::string r = format_ratio(ratio_of(p), 2);
  return base_all ? r : "over " + r;
}

/// The share a coverage curve had reached by time t (0 before its first node).
double coverage_at(const std::vector<std::pair<double, double>>& curve, double t) {
  double share = 0;
  for (const auto& [tc, c] : curve) {
    if (tc > t + 1e-9) break;
    share = c;
  }
  return share;
}

/// "map 34.8 % (30.1-40.2), data 88.1 % (...)" at each run's one-lap end.
std::string one_lap_coverage(const std::vector<const MappingTimeRun*>& runs) {
  if (runs.empty()) return "-";
  const auto spread = [&](auto f) {
    double lo = 1e300, hi = 0, mean = 0;
    for (const MappingTimeRun* m : runs) {
      const double c = f(*m);
      lo = std::min(lo, c);
      hi = std::max(hi, c);
      mean += c / static_cast<double>(runs.size());
    }
    return runs.size() > 1 ? fmt::format("{:.1f} % ({:.1f}-{:.1f})", 100 * mean, 100 * lo, 100 * hi)
                           : fmt::format("{:.1f} %", 100 * mean);
  };
  return fmt::format("map {}, data {}", spread([](const MappingTimeRun& m) { return coverage_at(m.coverage_curve, m.one_lap_end_s); }),
                     spread([](const MappingTimeRun& m) { return coverage_at(m.data_coverage_curve, m.one_lap_end_s); }));
}

double mean_interventions(const std::vector<const MappingTimeRun*>& runs) {
  double n = 0;
  for (const MappingTimeRun* m : runs) n += static_cast<double>(m->interventions.size()) / static_cast<double>(runs.size());
  return n;
}

}  // namespace

nlohmann::json mapping_time_json(const PaperResults& r) {
  const InterventionModel& m = r.mapping_model;
  nlohmann::json j;
  j["paper_s"] = {{"base", kPaperBaseMappingS}, {"proposed", kPaperProposedMappingS}};
  j["lap_s"] = r.lap_s;
  j["model"] = {{"scenario", m.scenario}, {"max_laps", m.max_laps}, {"backup_m", m.backup_m},
                {"min_wait_s", m.min_wait_s}, {"wait_step_s", m.wait_step_s}, {"max_wait_s", m.max_wait_s},
                {"relocalised_samples", m.relocalised_samples}, {"max_interventions", m.max_interventions},
                {"max_failed_waits", m.max_failed_waits},
                {"proposed_lost_std_m", m.proposed_lost_std_m}, {"coverage", m.coverage}, {"cell_m", m.cell_m},
                {"horizon_laps", m.horizon_laps}, {"extend_laps", m.extend_laps}};
  const auto run_json = [](const MappingTimeRun& x) {
    nlohmann::json e = {{"method", x.method}, {"seed", x.seed}, {"map_complete", x.done},
                        {"map_time_s", x.mapping_time_s}, {"map_coverage_end", x.final_coverage},
                        {"data_complete", x.data_done}, {"data_time_s", x.data_time_s},
                        {"data_coverage_end", x.final_data_coverage}, {"reachable_cells", x.reachable_cells},
                        {"simulated_s", x.simulated_s}, {"passes", x.passes}, {"nodes", x.nodes}};
    for (const auto& [share, t] : x.data_time_to) e["data_time_to"][fmt::format("{:.0f}%", 100 * share)] = t;
    e["interventions"] = nlohmann::json::array();
    for (const Intervention& iv : x.interventions) {
      e["interventions"].push_back({{"lost_s", iv.t_lost_s}, {"stop_s", iv.t_stop_s}, {"wait_s", iv.wait_s},
                                    {"resume_s", iv.resume_s}, {"relocalised", iv.relocalised}});
    }
    e["one_lap_end_s"] = x.one_lap_end_s;
    e["operator_gave_up"] = x.gave_up;
    return e;
  };
  for (const MappingTimeRun& x : r.mapping_time) j["runs"].push_back(run_json(x));
  for (const MappingTimeRun& x : r.mapping_stress) {
    j["stress_ips_outage"] = run_json(x);
    j["stress_ips_outage"]["scenario"] = kMappingOutageScenario;
  }
  return j;
}

std::string mapping_time_rows(const PaperResults& r) {
  const auto base = runs_of(r, "base"), proposed = runs_of(r, "proposed");
  if (base.empty()) return "";
  const auto map_t = [](const MappingTimeRun& m) { return m.mapping_time_s; };
  const auto map_done = [](const MappingTimeRun& m) { return m.done; };
  const auto map_end = [](const MappingTimeRun& m) { return m.final_coverage; };
  const auto data_t = [](const MappingTimeRun& m) { return m.data_time_s; };
  const auto data_done = [](const MappingTimeRun& m) { return m.data_done; };
  const auto data_end = [](const MappingTimeRun& m) { return m.final_data_coverage; };
  const int laps = r.mapping_model.max_laps;
  std::string s;
  s += fmt::format("| mapping time, map complete (95 % of the surface within {:.0f} cm) | {} | {} | {} | {:.0f} s vs {:.1f} s |\n",
                   100 * r.mapping_model.cell_m, times(base, map_t, map_done, map_end, laps),
                   times(proposed, map_t, map_done, map_end, laps), time_ratio(base, proposed, map_t, map_done),
                   kPaperBaseMappingS, kPaperProposedMappingS);
  s += fmt::format("| mapping time, data complete (the same at the true poses) | {} | {} | {} | {:.2f}x |\n",
                   times(base, data_t, data_done, data_end, laps), times(proposed, data_t, data_done, data_end, laps),
                   time_ratio(base, proposed, data_t, data_done), kPaperMappingRatio);
  for (std::size_t k = 0; k < base.front()->data_time_to.size(); ++k) {
    const double share = base.front()->data_time_to[k].first;
    const auto t_k = [k](const MappingTimeRun& m) { return m.data_time_to[k].second; };
    const auto done_k = [k](const MappingTimeRun& m) { return m.data_time_to[k].second >= 0; };
    s += fmt::format("| mapping time, data {:.0f} % complete | {} | {} | {} | |\n", 100 * share,
                     times(base, t_k, done_k, data_end, laps), times(proposed, t_k, done_k, data_end, laps),
                     time_ratio(base, proposed, t_k, done_k));
  }
  s += fmt::format("| operator interventions per run | {:.1f} | {:.1f} | | |\n", mean_interventions(base),
                   mean_interventions(proposed));
  // The timing variant: one lap and the interventions made in it.
  s += fmt::format("| one lap plus its interventions: covered at its end | {} | {} | | |\n", one_lap_coverage(base),
                   one_lap_coverage(proposed));
  // The base with a VO that stays lost until it re-registers (RTAB-Map's default).
  const auto stays = runs_of(r, kBaseStaysLost);
  if (!stays.empty()) {
    int gave_up = 0;
    for (const MappingTimeRun* m : stays) gave_up += m->gave_up ? 1 : 0;
    s += fmt::format("| mapping time, data complete, the base with a VO that stays lost until it re-registers (RTAB-Map's "
                     "Odom/ResetCountdown 0) | {} ({:.1f} interventions per run; the operator gave up on {} of {} seeds) | {} | {} | |\n",
                     times(stays, data_t, data_done, data_end, laps), mean_interventions(stays), gave_up, stays.size(),
                     times(proposed, data_t, data_done, data_end, laps), time_ratio(stays, proposed, data_t, data_done));
  }
  // The stress run: the loss criterion fires during a long IPS outage.
  for (const MappingTimeRun& x : r.mapping_stress) {
    int not_relocalised = 0;
    for (const Intervention& iv : x.interventions) not_relocalised += iv.relocalised ? 0 : 1;
    s += fmt::format("| beyond the paper: the proposed with the IPS out for 45 s of the lap (seed {}) | - | {} interventions ({} "
                     "not re-localised within the wait), data {} | | |\n",
                     x.seed, x.interventions.size(), not_relocalised,
                     x.data_done ? fmt::format("complete at {:.1f} s", x.data_time_s)
                                 : fmt::format("not complete within {} laps ({:.1f} % at the end)", laps, 100 * x.final_data_coverage));
  }
  // The control: the base's 1 Hz sampling with the true odometry, never lost.
  const auto truth = runs_of(r, kTruth1Hz);
  if (!truth.empty()) {
    s += fmt::format("| mapping time, data complete, the base's 1 Hz camera and mapper with the true odometry (never lost) | {} | {} | "
                     "{} (truth at 1 Hz / proposed) | |\n",
                     times(truth, data_t, data_done, data_end, laps), times(proposed, data_t, data_done, data_end, laps),
                     time_ratio(truth, proposed, data_t, data_done));
  }
  return s;
}

std::string mapping_time_html(const PaperResults& r) {
  const InterventionModel& m = r.mapping_model;
  std::string h = "<h2>Experiment 4: mapping time</h2>\n";
  h += fmt::format(
      "<p>The intervention model. The robot drives the mapping lap ({}: {:.1f} s, near the walls, at v 0.3 m/s and "
      "w 0.78 rad/s), up to {} times. Every move of the lap is a rest-to-rest move. Whenever the method's odometry is "
      "lost (the VO: a frame that does not register; the EKF: position std over {:.2f} m), the operator stops the robot at "
      "the end of its current move, backs it up {:.2f} m, waits at rest at least {:.1f} s and then in steps of {:.1f} s "
      "until the last {} odometry samples are not lost (at most {:.1f} s), drives the {:.2f} m forward again and goes "
      "on; after {} such waits in a row that did not re-localise the operator gives up and the run ends. Each "
      "intervention is simulated: the whole run is simulated again with it in the path. Starting up is not a "
      "loss. <b>Done</b>: the map covers {:.0f} % of the reachable surface, the {:.0f} cm cells of the room's surfaces "
      "that the first lap sees from the true poses (a map at 10 Hz made with the ground truth as odometry). <b>Map "
      "complete</b> counts the map's points at the mapper's final optimised poses, each covering the cell of the true "
      "surface nearest to it when within {:.0f} cm; <b>data complete</b> counts the same nodes at their true poses (enough "
      "has been driven and taken, however wrong the poses), which is what the operator can see: the robot drives on until the "
      "data is complete or the laps run out. A run not complete is reported as such, with its coverage at the end. The paper's operator judged completeness by eye; its runs took {:.0f} s (base) and {:.1f} s (proposed).</p>\n",
      m.scenario, r.lap_s, m.max_laps, m.proposed_lost_std_m, m.backup_m, m.min_wait_s, m.wait_step_s,
      m.relocalised_samples, m.max_wait_s, m.backup_m, m.max_failed_waits, 100 * m.coverage, 100 * m.cell_m, 100 * m.cell_m,
      kPaperBaseMappingS, kPaperProposedMappingS);
  h += fmt::format(
      "<p>Beside the two methods: <b>{}</b>, the base's 1 Hz camera and mapper with the true trajectory as its odometry "
      "(never lost, no error), shows what the base's sampling alone allows; <b>{}</b> is the base with a VO that stays lost until a frame registers with its last keyframe again (RTAB-Map's default), where ours restarts at once from the predicted pose; <b>one lap plus its interventions</b> "
      "(results.md) is the coverage at the end of the first lap with the interventions made during it, the timing of a "
      "single lap. The stress run (the first seed) drives the lap with the IPS out from 12 to 57 s: with wheels and IMU "
      "alone the fused position std grows until it passes {:.2f} m, and the operator intervenes as for the base.</p>\n",
      kTruth1Hz, kBaseStaysLost, m.proposed_lost_std_m);
  h += "<table><tr><th>seed</th><th>method</th><th>map complete</th><th>data complete</th><th>interventions</th>"
       "<th>driven</th><th>nodes</th><th>simulation passes</th></tr>\n";
  std::vector<std::pair<std::string, const MappingTimeRun*>> rows;
  for (const MappingTimeRun& x : r.mapping_time) rows.emplace_back(x.method, &x);
  for (const MappingTimeRun& x : r.mapping_stress) rows.emplace_back("proposed, IPS out 12-57 s (stress)", &x);
  for (const auto& [name, p] : rows) {
    const MappingTimeRun& x = *p;
    h += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.1f} s</td><td>{}</td><td>{}</td></tr>\n",
                     x.seed, name,
                     x.done ? fmt::format("{:.1f} s", x.mapping_time_s) : fmt::format("no ({:.1f} %)", 100 * x.final_coverage),
                     x.data_done ? fmt::format("{:.1f} s", x.data_time_s)
                                 : fmt::format("no ({:.1f} %)", 100 * x.final_data_coverage),
                     x.interventions.size(), x.simulated_s, x.nodes, x.passes);
  }
  h += "</table>\n";
  for (const auto& [name, p] : rows) {
    const MappingTimeRun& x = *p;
    if (x.interventions.empty() || x.seed != r.options.first_seed) continue;
    h += fmt::format("<p>Interventions, {} seed {} (lost at / stopped at / waited / drove on at, s):", name, x.seed);
    for (const Intervention& iv : x.interventions) {
      h += fmt::format(" {:.1f} / {:.1f} / {:.1f}{} / {:.1f};", iv.t_lost_s, iv.t_stop_s, iv.wait_s,
                       iv.relocalised ? "" : " (not re-localised)", iv.resume_s);
    }
    h += "</p>\n";
  }
  return h;
}

std::pair<std::string, std::string> mapping_time_plot(const PaperResults& r, const std::filesystem::path& dir) {
  std::string plot = fmt::format(
      "set title 'Mapping time: share of the reachable surface covered (seed {})'\nset xlabel 'time [s]'\n"
      "set ylabel 'covered [%]'\nset grid\nset yrange [0:100]\nset key bottom right\nset arrow from graph 0, first {:.0f} "
      "to graph 1, first {:.0f} nohead dt 2\nplot ",
      r.options.first_seed, 100 * r.mapping_model.coverage, 100 * r.mapping_model.coverage);
  bool first = true;
  for (const MappingTimeRun& x : r.mapping_time) {
    if (x.seed != r.options.first_seed) continue;
    std::string d;
    for (std::size_t i = 0; i < x.coverage_curve.size(); ++i) {
      d += fmt::format("{:.3f} {:.3f} {:.3f}\n", x.coverage_curve[i].first, 100 * x.coverage_curve[i].second,
                       100 * x.data_coverage_curve[i].second);
    }
    write_text_file((dir / fmt::format("mapping_{}.dat", x.method)).string(), d);
    const char* colour = x.method == "base"             ? "#3366cc"
                         : x.method == kTruth1Hz        ? "#777777"
                         : x.method == kBaseStaysLost ? "#66aa33"
                                                        : "#cc3333";
    plot += fmt::format("{}'mapping_{}.dat' u 1:2 w l lw 2 lc rgb '{}' t '{}: map', '' u 1:3 w l lw 1 dt 3 lc rgb '{}' t "
                        "'{}: data (true poses)'",
                        first ? "" : ", ", x.method, colour, x.method, colour, x.method);
    first = false;
  }
  return {"mapping_time", plot};
}

}  // namespace fusionmap::experiment
