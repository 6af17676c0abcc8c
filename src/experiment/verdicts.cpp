#include "experiment/verdicts.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "experiment/paper_figures.hpp"
#include "experiment/report_stats.hpp"

namespace fusionmap::experiment {

std::string to_string(Outcome o) {
  switch (o) {
    case Outcome::kReproduced: return "reproduced";
    case Outcome::kPartly: return "partly";
    case Outcome::kNot: return "not reproduced";
  }
  return "?";
}

namespace {

std::string seeds_note(const Interval& i) {
  return i.has_interval() ? fmt::format("{} seeds", i.n) : "one seed, so no interval";
}

Verdict at_rest(const PaperResults& r) {
  const Paired p = rest_std_pairs(r);
  const Interval i = ratio_of(p);
  double b = 0, q = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    b += p.num[k] / p.size();
    q += p.den[k] / p.size();
  }
  Verdict v;
  v.experiment = "1, at rest (Fig. 2)";
  v.claim = "the fused position at rest is steadier than the visual odometry's";
  v.figure = fmt::format("position std, base / proposed: {} ({}; {:.2f} mm against {:.2f} mm)", format_ratio(i, 2),
                         seeds_note(i), 1e3 * b, 1e3 * q);
  if (above(i, 1.0)) {
    v.outcome = Outcome::kReproduced;
    v.why = "the visual odometry moves more at rest than the fused estimate.";
  } else if (below(i, 1.0)) {
    v.outcome = Outcome::kNot;
    const Paired fx = rest_std_pairs(r, kBaseCameraEffects);
    double e = 0;
    for (double x : fx.num) e += x / fx.size();
    v.why = "our VO matches each frame against its keyframe's 3D points, so the per-frame colour and depth noise the "
            "renderer draws hardly moves it, while the fused estimate follows the IPS's noise" +
            (fx.size() > 0 ? fmt::format("; with gain steps, flicker and correlated depth error on, the base's std is "
                                         "{:.2f} mm ({} of the proposed's)",
                                         1e3 * e, format_ratio(ratio_of(fx), 2))
                           : std::string()) +
            ".";
  } else {
    v.outcome = Outcome::kPartly;
    v.why = "the interval holds 1: at the 95 % level neither method is the steadier.";
  }
  return v;
}

/// "; at v 0.3 w 0.78 the base is 286 mm against 16 mm (the paper: about 100 against 10 mm), at 30 Hz 107 mm".
std::string fastest_note(const PaperResults& r) {
  const std::vector<std::string> s = trajectory_settings(r);
  if (s.empty()) return "";
  const Paired p = ate_pairs(r, s.back());
  const Paired f = full_rate_ate_pairs(r, s.back());
  const double b = mean_of(p.num).estimate, q = mean_of(p.den).estimate;
  std::string out = fmt::format("; on the fastest setting the base is {:.0f} mm against {:.0f} mm (the paper: about {:.0f} "
                                "against {:.0f} mm)",
                                1e3 * b, 1e3 * q, 1e3 * kPaperFastestBaseM, 1e3 * kPaperFastestProposedM);
  if (f.size() > 0) out += fmt::format(", and the base's VO at 30 Hz {:.0f} mm", 1e3 * mean_of(f.num).estimate);
  return out;
}

/// " Against the base's VO at 30 Hz the proposed is better on 4 of 4 settings, by 2.1-6.5x (...)."
std::string full_rate_note(const PaperResults& r) {
  int better = 0, n = 0;
  double lo = 1e300, hi = 0;
  for (const std::string& s : trajectory_settings(r)) {
    const Paired f = full_rate_ate_pairs(r, s);
    if (f.size() == 0) continue;
    const Interval i = ratio_of(f);
    ++n;
    better += above(i, 1.0) ? 1 : 0;
    lo = std::min(lo, i.estimate);
    hi = std::max(hi, i.estimate);
  }
  if (n == 0) return "";
  return fmt::format(" Against the base's visual odometry at the camera's 30 Hz, the proposed is better at the 95 % level on "
                     "{} of {} settings, by {:.1f}-{:.1f}x (ratio of means).",
                     better, n, lo, hi);
}

Verdict trajectory(const PaperResults& r) {
  Verdict v;
  v.experiment = "2, trajectory error (Fig. 3)";
  v.claim = fmt::format("the proposed ATE is {:.0f}-{:.0f}x lower than the base's; about {:.2f} m vs {:.2f} m at v 0.3, w 0.78",
                        kPaperRatioMin, kPaperRatioMax, kPaperFastestBaseM, kPaperFastestProposedM);
  int better = 0, in_range = 0, n = 0;
  bool intervals = true;
  std::vector<double> ratios;
  std::string figs;
  for (const std::string& s : trajectory_settings(r)) {
    const Interval i = ratio_of(ate_pairs(r, s));
    const auto any = std::find_if(r.trajectory.begin(), r.trajectory.end(), [&](const TrajectoryRun& t) { return t.setting == s; });
    figs += fmt::format("{}v {:.2f} w {:.2f}: {}", figs.empty() ? "" : "; ", any->v_mps, any->w_radps, format_ratio(i));
    ++n;
    better += above(i, 1.0) ? 1 : 0;
    in_range += (i.has_interval() ? i.overlaps(kPaperRatioMin, kPaperRatioMax)
                                  : i.estimate >= kPaperRatioMin && i.estimate <= kPaperRatioMax) ? 1 : 0;
    ratios.push_back(i.estimate);
    intervals = intervals && i.has_interval();
  }
  v.figure = fmt::format("ATE, base / proposed: {}", figs);
  const bool grows = ratios.size() > 1 && ratios.back() > ratios.front();
  if (better == n && in_range == n) {
    v.outcome = Outcome::kReproduced;
    v.why = fmt::format("on every setting the proposed is better and the ratio meets the paper's {:.0f}-{:.0f}x.",
                        kPaperRatioMin, kPaperRatioMax);
  } else if (better == n) {
    v.outcome = Outcome::kPartly;
    v.why = fmt::format("the proposed is better on every setting{}, but on {} of {} settings the ratio{} misses the "
                        "paper's {:.0f}-{:.0f}x{}.",
                        grows ? " and its lead grows from the slowest setting to the fastest" : "", n - in_range, n,
                        intervals ? "'s interval" : "", kPaperRatioMin, kPaperRatioMax, fastest_note(r));
  } else {
    v.outcome = Outcome::kNot;
    v.why = fmt::format("on {} of {} settings the proposed is not better at the 95 % level.", n - better, n);
  }
  v.why += full_rate_note(r);
  return v;
}

Verdict density(const PaperResults& r) {
  const Paired p = paired(
      r.density, [](const DensityRun&) { return true; }, [](const DensityRun& d) { return static_cast<double>(d.proposed.points); },
      [](const DensityRun& d) { return static_cast<double>(d.base.points); });
  const Interval i = ratio_of(p);
  double nb = 0, np = 0;
  int more = 0;
  for (const DensityRun& d : r.density) {
    nb += static_cast<double>(d.base.nodes) / r.density.size();
    np += static_cast<double>(d.proposed.nodes) / r.density.size();
    more += d.proposed.points > d.base.points ? 1 : 0;
  }
  Verdict v;
  v.experiment = "3, map density (Fig. 4)";
  v.claim = fmt::format("the proposed map of the 2 s scan has {:.2f}x the base's points ({} vs {})", kPaperDensityRatio,
                        kPaperProposedPoints, kPaperBasePoints);
  double lo = 1e300, hi = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    lo = std::min(lo, p.num[k] / p.den[k]);
    hi = std::max(hi, p.num[k] / p.den[k]);
  }
  v.figure = fmt::format("points, proposed / base: {} ({}{}; the proposed has more on {} of {})", format_ratio(i, 2),
                         seeds_note(i), i.has_interval() ? fmt::format("; per seed {:.2f}-{:.2f}x", lo, hi) : "", more,
                         r.density.size());
  const bool holds = i.has_interval() && i.contains(kPaperDensityRatio);
  const Interval late = ratio_of(paired(
      r.density, [](const DensityRun&) { return true; }, [](const DensityRun& d) { return static_cast<double>(d.late_proposed.points); },
      [](const DensityRun& d) { return static_cast<double>(d.late_base.points); }));
  const std::string nodes = fmt::format("{:.1f} nodes against the base's {:.1f}; after the fused heading is acquired, {:.0f}-{:.0f} s: {}",
                                        np, nb, r.late_scan_start_s, r.late_scan_end_s, format_ratio(late, 2));
  if (above(i, 1.0) && holds) {
    v.outcome = Outcome::kReproduced;
    v.why = fmt::format("the proposed map is the denser, by a factor whose interval holds the paper's ({}).", nodes);
  } else if (above(i, 1.0)) {
    v.outcome = Outcome::kPartly;
    v.why = fmt::format("the proposed map is the denser, but the {} misses the paper's {:.2f}x ({}).",
                        i.has_interval() ? "interval" : "ratio", kPaperDensityRatio, nodes);
  } else {
    v.outcome = Outcome::kNot;
    v.why = fmt::format("the interval {} 1: at the mapper's default update thresholds the count follows the nodes made "
                        "({}), not the 10 Hz rate; the paper's {:.2f}x lies {} it.",
                        i.has_interval() ? (i.contains(1.0) ? "holds" : "lies below") : "(one seed) is not above",
                        nodes, kPaperDensityRatio, holds ? "inside" : "outside");
  }
  return v;
}

/// What the control says: " With the true odometry at the base's 1 Hz the data is complete in
/// 61.2 s on every seed: the odometry's losses, not the 1 Hz sampling, keep the base from completing."
std::string truth_note(const std::vector<const MappingTimeRun*>& truth) {
  if (truth.empty()) return "";
  double t = 0;
  int done = 0;
  for (const MappingTimeRun* m : truth) {
    if (!m->data_done) continue;
    ++done;
    t += m->data_time_s;
  }
  const int n = static_cast<int>(truth.size());
  if (done == 0) {
    return fmt::format(" With the true odometry at the base's 1 Hz the data is not complete on any of {} seeds either: "
                       "the 1 Hz sampling alone keeps the base from completing.",
                       n);
  }
  if (done < n) {
    return fmt::format(" With the true odometry at the base's 1 Hz the data is complete on only {} of {} seeds (in {:.1f} s): "
                       "the 1 Hz sampling and the odometry's losses both count.",
                       done, n, t / done);
  }
  return fmt::format(" With the true odometry at the base's 1 Hz the data is complete in {:.1f} s on every seed: the "
                     "odometry's losses, not the 1 Hz sampling, keep the base from completing.",
                     t / done);
}

Verdict mapping_time(const PaperResults& r) {
  std::vector<const MappingTimeRun*> base, proposed, truth;
  for (const MappingTimeRun& m : r.mapping_time) {
    if (m.method == "base") base.push_back(&m);
    if (m.method == kTruth1Hz) truth.push_back(&m);
    if (m.method == "proposed") proposed.push_back(&m);
  }
  Paired p;  // Base (its driven time when never complete: a lower bound) over proposed, by seed.
  int base_done = 0, proposed_done = 0;
  for (const MappingTimeRun* b : base) {
    const auto q = std::find_if(proposed.begin(), proposed.end(), [&](const MappingTimeRun* x) { return x->seed == b->seed; });
    if (q == proposed.end()) continue;
    p.num.push_back(b->data_done ? b->data_time_s : b->simulated_s);
    p.den.push_back((*q)->data_time_s);
    base_done += b->data_done ? 1 : 0;
    proposed_done += (*q)->data_done ? 1 : 0;
  }
  const int n = static_cast<int>(p.size());
  Verdict v;
  v.experiment = "4, mapping time (Fig. 5)";
  v.claim = fmt::format("the proposed maps the room {:.2f}x faster ({:.0f} s vs {:.1f} s, 5 runs)", kPaperMappingRatio,
                        kPaperBaseMappingS, kPaperProposedMappingS);
  if (proposed_done < n || n == 0) {
    v.outcome = Outcome::kNot;
    v.figure = fmt::format("the proposed's data complete on {} of {} seeds", proposed_done, n);
    v.why = "the proposed method does not complete the map within the laps on every seed.";
    return v;
  }
  const Interval i = ratio_of(p);
  const Interval t = mean_of(p.den);
  const std::string prop = fmt::format("proposed complete in {:.1f} s{}", t.estimate,
                                       t.has_interval() ? fmt::format(" [{:.1f}, {:.1f}]", t.lo, t.hi) : "");
  if (base_done == n) {
    v.figure = fmt::format("time to data complete, base / proposed: {}; {}", format_ratio(i, 2), prop);
    if (above(i, 1.0) && i.has_interval() && i.contains(kPaperMappingRatio)) {
      v.outcome = Outcome::kReproduced;
      v.why = "the proposed completes the map faster, by a factor whose interval holds the paper's.";
    } else if (above(i, 1.0)) {
      v.outcome = Outcome::kPartly;
      v.why = fmt::format("the proposed completes the map faster, but the interval misses the paper's {:.2f}x.", kPaperMappingRatio);
    } else {
      v.outcome = Outcome::kNot;
      v.why = "at the 95 % level the proposed is not the faster.";
    }
    return v;
  }
  v.figure = fmt::format("base not complete within {} laps on {} of {} seeds; {}; base / proposed over {} (the base's "
                         "time driven as a lower bound)",
                         r.mapping_model.max_laps, n - base_done, n, prop, format_ratio(i, 2));
  if (above(i, 1.0)) {
    v.outcome = Outcome::kPartly;
    v.why = fmt::format("the proposed is the faster, but its factor cannot be measured: the base loses its odometry so often "
                        "that it does not complete the map within {} laps, where the paper's base took {:.0f} s.{}",
                        r.mapping_model.max_laps, kPaperBaseMappingS, truth_note(truth));
  } else {
    v.outcome = Outcome::kNot;
    v.why = "even counting the base's time driven, the proposed is not the faster at the 95 % level.";
  }
  return v;
}

}  // namespace

std::vector<Verdict> paper_verdicts(const PaperResults& r) {
  std::vector<Verdict> out;
  if (!r.rest.empty()) out.push_back(at_rest(r));
  if (!r.trajectory.empty()) out.push_back(trajectory(r));
  if (!r.density.empty()) out.push_back(density(r));
  if (!r.mapping_time.empty()) out.push_back(mapping_time(r));
  return out;
}

std::string verdicts_markdown(const std::vector<Verdict>& v) {
  std::string m = "| experiment: the paper's claim | verdict | the figure that decides it (95 % bootstrap interval over seeds) | why |\n"
                  "|---|---|---|---|\n";
  for (const Verdict& x : v) {
    m += fmt::format("| {}: {} | **{}** | {} | {} |\n", x.experiment, x.claim, to_string(x.outcome), x.figure, x.why);
  }
  return m;
}

nlohmann::json verdicts_json(const std::vector<Verdict>& v) {
  nlohmann::json j = nlohmann::json::array();
  for (const Verdict& x : v) {
    j.push_back({{"experiment", x.experiment}, {"claim", x.claim}, {"verdict", to_string(x.outcome)}, {"figure", x.figure},
                 {"why", x.why}});
  }
  return j;
}

}  // namespace fusionmap::experiment
