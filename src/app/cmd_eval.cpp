#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "eval/metrics.hpp"
#include "eval/report.hpp"
#include "eval/rpe.hpp"
#include "eval/stationary.hpp"
#include "io/csv.hpp"
#include "io/trajectory_io.hpp"

namespace fusionmap::app {

namespace {

nlohmann::json stats_json(const ErrorStats& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std},
          {"min", s.min},   {"max", s.max},   {"sse", s.sse},       {"n", s.n}};
}
nlohmann::json vec_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

struct Opts {
  std::string gt;
  std::vector<std::string> est;
  std::string align = "se3";
  std::size_t n_align = 0;
  double max_diff = 0.01;
  double offset = 0.0;
  bool greedy = false;
  double rpe_delta = 1.0;
  std::string rpe_unit = "f";
  bool all_pairs = false;
  bool pairs_from_reference = false;
  bool segments = false;
  std::vector<double> segment_lengths;
  std::string gt_kitti_times;
  std::vector<std::string> est_kitti_times;
  bool stationary = false;
  bool no_report = false;
  std::string out;
};

/// Reads an evaluation input (TUM, EuRoC, or KITTI with `kitti_times`): equal stamps are accepted
/// with a warning, stamps going back are an error.
Trajectory read_input(const std::string& path, const std::string& kitti_times, const StampOptions& stamps) {
  const Trajectory t = kitti_times.empty() ? read_trajectory(path, stamps) : read_kitti(path, kitti_times, stamps);
  if (const std::size_t dup = count_duplicate_stamps(t); dup > 0) {
    spdlog::warn("{}: {} poses have the same stamp as the one before; each is matched as evo does (the nearest "
                 "stamp within --max-diff, the first row on a tie)",
                 path, dup);
  }
  return t;
}

nlohmann::json evaluate_one(const Opts& o, const Trajectory& gt, const StampOptions& stamps, std::size_t k,
                            EstimateReport& rep) {
  const std::string& path = o.est[k];
  AteOptions opt;
  opt.align = parse_align_mode(o.align);
  opt.n_align = o.n_align;
  opt.association = {o.max_diff, o.offset, o.greedy};
  const Trajectory est = read_input(path, k < o.est_kitti_times.size() ? o.est_kitti_times[k] : "", stamps);
  const AteResult r = compute_ate(gt, est, opt);
  RpeOptions rpe_opt{o.rpe_delta, parse_delta_unit(o.rpe_unit), o.all_pairs};
  rpe_opt.pairs_from_reference = o.pairs_from_reference;
  const RpeResult rpe = compute_rpe(r.gt_matched, r.est_aligned, rpe_opt);
  rep.name = std::filesystem::path(path).filename().string();
  rep.ate = r;
  rep.rpe = rpe;
  const auto& s = r.translation_m;
  fmt::print("{:<28} {:>7} {:>9.4f}m {:>9.4f}m {:>9.4f}m {:>9.4f}m {:>9.4f}m {:>8.3f}deg {:>9.4f}m\n",
             std::filesystem::path(path).filename().string(), r.matched, s.mean, s.rmse, s.median, s.std, s.max,
             r.rotation_deg.rmse, rpe.translation_m.rmse);
  fmt::print("    alignment {}: scale {:.6f}, t = [{:.4f}, {:.4f}, {:.4f}]\n", o.align, r.alignment.scale, r.alignment.t.x(),
             r.alignment.t.y(), r.alignment.t.z());
  nlohmann::json j = {{"estimate", path},
                      {"matched", r.matched},
                      {"align", o.align},
                      {"scale", r.alignment.scale},
                      {"R", {{r.alignment.R(0, 0), r.alignment.R(0, 1), r.alignment.R(0, 2)},
                             {r.alignment.R(1, 0), r.alignment.R(1, 1), r.alignment.R(1, 2)},
                             {r.alignment.R(2, 0), r.alignment.R(2, 1), r.alignment.R(2, 2)}}},
                      {"t", vec_json(r.alignment.t)},
                      {"ate_translation_m", stats_json(r.translation_m)},
                      {"ate_rotation_deg", stats_json(r.rotation_deg)},
                      {"rpe", {{"delta", o.rpe_delta}, {"unit", o.rpe_unit}, {"all_pairs", o.all_pairs},
                               {"pairs_from_reference", o.pairs_from_reference}, {"pairs", rpe.pairs}, {"translation_m", stats_json(rpe.translation_m)},
                               {"rotation_deg", stats_json(rpe.rotation_deg)}}}};
  if (o.segments) {
    nlohmann::json segs = nlohmann::json::array();
    rep.segments = compute_segment_errors(r.gt_matched, r.est_aligned, o.segment_lengths);
    for (const auto& seg : rep.segments) {
      segs.push_back({{"length_m", seg.length_m}, {"translation_m", stats_json(seg.translation_m)},
                      {"translation_percent", stats_json(seg.translation_percent)}, {"yaw_deg", stats_json(seg.yaw_deg)}});
      fmt::print("    segment {:6.2f} m: end-point error mean {:.4f} m ({:.2f} %), yaw {:.3f} deg over {} samples\n",
                 seg.length_m, seg.translation_m.mean, seg.translation_percent.mean, seg.yaw_deg.mean, seg.translation_m.n);
    }
    j["segments"] = segs;
  }
  if (o.stationary) {
    std::vector<Eigen::Vector3d> p;
    for (const auto& e : r.est_aligned) p.push_back(e.p);
    const StationaryStats st = analyse_stationary(r.t, r.error_vectors_m, p);
    rep.stationary = st;
    fmt::print("    at rest: std x {:.2f} y {:.2f} z {:.2f} mm; peak-to-peak x {:.2f} y {:.2f} mm; drift {:.3f} {:.3f} mm/s; "
               "largest jump {:.2f} mm at {:.2f} s\n",
               st.std_m.x() * 1e3, st.std_m.y() * 1e3, st.std_m.z() * 1e3, st.peak_to_peak_m.x() * 1e3,
               st.peak_to_peak_m.y() * 1e3, st.drift_mps.x() * 1e3, st.drift_mps.y() * 1e3, st.max_jump_m * 1e3,
               st.max_jump_t);
    j["stationary"] = {{"mean_m", vec_json(st.mean_m)},        {"std_m", vec_json(st.std_m)},
                       {"peak_to_peak_m", vec_json(st.peak_to_peak_m)}, {"drift_mps", vec_json(st.drift_mps)},
                       {"max_jump_m", st.max_jump_m},          {"max_jump_t", st.max_jump_t},
                       {"duration_s", st.duration_s}};
  }
  return j;
}

}  // namespace

Runner add_eval(CLI::App& app) {
  auto o = std::make_shared<Opts>();
  app.add_option("--gt", o->gt, "Ground-truth trajectory (TUM, or EuRoC .csv)")->required();
  app.add_option("--est", o->est, "Estimated trajectories (TUM, or EuRoC .csv); repeat for several")->required();
  app.add_option("--align", o->align, "Alignment: none, origin, se2, se3, sim3, posyaw")->capture_default_str();
  app.add_option("--n-align", o->n_align, "Align on the first N matched poses only (0 = all; se3 and sim3 need 3, se2 and posyaw work from 1)")->capture_default_str();
  app.add_option("--max-diff", o->max_diff, "Largest time difference for matching poses, s")->capture_default_str();
  app.add_option("--offset", o->offset, "Time offset added to the estimates' stamps, s")->capture_default_str();
  app.add_flag("--greedy", o->greedy, "TUM benchmark's one-to-one greedy association (use --max-diff 0.02 as TUM)");
  app.add_option("--rpe-delta", o->rpe_delta, "RPE pose-pair spacing")->capture_default_str();
  app.add_option("--rpe-unit", o->rpe_unit, "RPE spacing unit: f (frames), m (metres), s (seconds)")->capture_default_str();
  app.add_flag("--all-pairs", o->all_pairs, "RPE over all pairs, not only consecutive ones");
  app.add_flag("--pairs-from-reference", o->pairs_from_reference,
               "Choose the RPE pairs on the ground truth (evo's --pairs_from_reference), not on the estimate");
  app.add_flag("--segments", o->segments, "rpg-style relative error over 10-50 % sub-trajectory lengths");
  app.add_option("--segment-lengths", o->segment_lengths, "Sub-trajectory lengths in metres instead (implies --segments)");
  app.add_option("--gt-kitti-times", o->gt_kitti_times, "The ground truth is KITTI poses; their stamps are in this file");
  app.add_option("--est-kitti-times", o->est_kitti_times,
                 "The estimates are KITTI poses; one stamps file per --est, in the same order");
  app.add_flag("--stationary", o->stationary, "Analyse the estimate as a robot at rest (paper Fig. 2)");
  app.add_option("--out", o->out, "Output directory: results.json, plots/ (PNG, SVG) and report.html");
  app.add_flag("--no-report", o->no_report, "With --out, write results.json only (no plots, no HTML)");
  return [o]() {
    // Stamps are read exactly and kept as seconds since the ground truth's first stamp, so that
    // nanosecond stamps near 1.4e18 stay distinct in a double.
    StampOptions stamps;
    stamps.order = StampOrder::kNonDecreasing;
    stamps.origin_ns = first_stamp_ns(o->gt_kitti_times.empty() ? o->gt : o->gt_kitti_times);
    const Trajectory gt = read_input(o->gt, o->gt_kitti_times, stamps);
    if (!o->segment_lengths.empty()) o->segments = true;
    if (!o->est_kitti_times.empty() && o->est_kitti_times.size() != o->est.size()) {
      spdlog::error("--est-kitti-times needs one file per --est ({} given for {})", o->est_kitti_times.size(), o->est.size());
      return 2;
    }
    fmt::print("{:<28} {:>7} {:>10} {:>10} {:>10} {:>10} {:>10} {:>11} {:>10}\n", "estimate", "matched", "ATE mean",
               "rmse", "median", "std", "max", "rot rmse", "RPE rmse");
    nlohmann::json results = nlohmann::json::array();
    std::vector<EstimateReport> reports(o->est.size());
    for (std::size_t i = 0; i < o->est.size(); ++i) results.push_back(evaluate_one(*o, gt, stamps, i, reports[i]));
    if (!o->out.empty()) {
      std::filesystem::create_directories(o->out);
      const nlohmann::json doc = {{"groundtruth", o->gt}, {"time_origin_ns", *stamps.origin_ns}, {"results", results}};
      write_text_file((std::filesystem::path(o->out) / "results.json").string(), doc.dump(2) + "\n");
      spdlog::info("wrote {}/results.json", o->out);
      if (!o->no_report) {
        const ReportFiles f = write_report(o->out, "fusionmap evaluation: " + o->gt, reports);
        spdlog::info("wrote {} and {} plots (PNG + SVG) in {}/plots", f.html, f.png.size(), o->out);
      }
    }
    return 0;
  };
}

}  // namespace fusionmap::app
