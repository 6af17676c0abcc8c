// `fusionmap experiment paper --quick` end to end: the three experiments run on one seed, and the
// report, results.json and results.md are written with every figure; the fused odometry beats the
// 1 Hz visual odometry at the fastest setting and the 10 Hz map has more points; experiment 4's
// interventions and coverage curves are checked on its runs (mapping_time_checks.hpp).
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "eval/metrics.hpp"
#include "eval/stationary.hpp"
#include "experiment/paper_experiment.hpp"
#include "io/trajectory_io.hpp"
#include "mapping_time_checks.hpp"
#include "mapping/ply.hpp"
#include "sim/map_truth.hpp"
#include "sim/scenario.hpp"
#include "sim/scene.hpp"
#include "test_util.hpp"

namespace fusionmap::experiment {
namespace {

double mean_ate(const std::string& gt, const std::string& est, AlignMode align = AlignMode::kNone) {
  AteOptions o;
  o.align = align;
  return compute_ate(read_tum(gt), read_tum(est), o).translation_m.mean;
}

/// Recomputes results.json's figures from what the run wrote in runs/, with the evaluator and the
/// map measures, as a user checking the report would.
void expect_figures_recomputed(const std::string& out, const nlohmann::json& j) {
  const std::string runs = out + "/runs/";
  for (const nlohmann::json& x : j["experiment_1_at_rest"]["runs"]) {
    const std::string stem = fmt::format("{}rest_{}_seed{}", runs, x["method"].get<std::string>(), x["seed"].get<int>());
    AteOptions o;
    o.align = AlignMode::kNone;
    const AteResult a = compute_ate(read_tum(stem + "_gt.tum"), read_tum(stem + ".tum"), o);
    std::vector<Eigen::Vector3d> p;
    for (const StampedPose& s : a.est_aligned) p.push_back(s.p);
    const StationaryStats st = analyse_stationary(a.t, a.error_vectors_m, p);
    EXPECT_NEAR(st.std_m.x(), x["std_x_m"].get<double>(), 1e-7) << stem;
    EXPECT_NEAR(st.std_m.y(), x["std_y_m"].get<double>(), 1e-7) << stem;
    EXPECT_NEAR(st.max_jump_m, x["largest_jump_m"].get<double>(), 1e-7) << stem;
  }
  for (const nlohmann::json& t : j["experiment_2_trajectory"]["runs"]) {
    const std::string stem = fmt::format("{}{}_seed{}", runs, t["setting"].get<std::string>(), t["seed"].get<int>());
    EXPECT_NEAR(mean_ate(stem + "_gt.tum", stem + "_base.tum"), t["base_ate_m"].get<double>(), 1e-7) << stem;
    EXPECT_NEAR(mean_ate(stem + "_gt.tum", stem + "_proposed.tum"), t["proposed_ate_m"].get<double>(), 1e-7) << stem;
    ASSERT_TRUE(t.contains("base_mapper_ate_m")) << stem << ": every run maps";
    EXPECT_NEAR(mean_ate(stem + "_gt.tum", stem + "_base_mapper.tum"), t["base_mapper_ate_m"].get<double>(), 1e-7) << stem;
    EXPECT_NEAR(mean_ate(stem + "_gt.tum", stem + "_proposed_mapper.tum"), t["proposed_mapper_ate_m"].get<double>(), 1e-7)
        << stem;
    // The paper's metric: each mapper's input odometry at its nodes against its final graph.
    EXPECT_NEAR(mean_ate(stem + "_base_mapper.tum", stem + "_base_mapper_odometry.tum"), t["base_vs_own_mapper_m"].get<double>(),
                1e-7) << stem;
    EXPECT_NEAR(mean_ate(stem + "_proposed_mapper.tum", stem + "_proposed_mapper_odometry.tum"),
                t["proposed_vs_own_mapper_m"].get<double>(), 1e-7) << stem;
    if (t.contains("base_ate_se3_aligned_m")) {
      EXPECT_NEAR(mean_ate(stem + "_gt.tum", stem + "_base.tum", AlignMode::kSE3), t["base_ate_se3_aligned_m"].get<double>(), 1e-7)
          << stem;
      EXPECT_NEAR(mean_ate(stem + "_gt.tum", stem + "_proposed.tum", AlignMode::kSE3),
                  t["proposed_ate_se3_aligned_m"].get<double>(), 1e-7) << stem;
    }
    if (t.contains("base_30hz_ate_m")) {
      EXPECT_NEAR(mean_ate(stem + "_gt.tum", stem + "_base_30hz.tum"), t["base_30hz_ate_m"].get<double>(), 1e-7) << stem;
      EXPECT_NEAR(mean_ate(stem + "_gt.tum", stem + "_base_30hz_mapper.tum"), t["base_30hz_mapper_1hz_ate_m"].get<double>(),
                  1e-7) << stem;
      EXPECT_NEAR(mean_ate(stem + "_base_30hz_mapper.tum", stem + "_base_30hz_mapper_odometry.tum"),
                  t["base_30hz_against_its_own_map_m"].get<double>(), 1e-7) << stem;
    }
  }
  const Scene scene(load_scenario(resolve_scenario("scan")).world);
  for (const nlohmann::json& d : j["experiment_3_density"]["runs"]) {
    for (const char* method : {"base", "proposed"}) {
      const std::string path = fmt::format("{}scan_seed{}_{}.ply", runs, d["seed"].get<int>(), method);
      std::vector<Eigen::Vector3d> pts;
      for (const mapping::ColouredPoint& c : mapping::read_ply(path)) pts.push_back(c.p.cast<double>());
      const nlohmann::json& m = d[method];
      EXPECT_EQ(static_cast<long>(pts.size()), m["points"].get<long>()) << path;
      EXPECT_EQ(covered_surface_cells(scene, pts), m["covered_1cm_cells"].get<long>()) << path;
      EXPECT_NEAR(cloud_accuracy(scene, pts).mean_m, m["distance_mean_m"].get<double>(), 1e-9) << path;
    }
  }
}

void expect_same(const Trajectory& a, const Trajectory& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].t, b[i].t) << what << " " << i;
    ASSERT_EQ(a[i].p, b[i].p) << what << " " << i;
    ASSERT_EQ(a[i].q.coeffs(), b[i].q.coeffs()) << what << " " << i;
  }
}

void expect_same(const DensityMethod& a, const DensityMethod& b, const std::string& what) {
  EXPECT_EQ(a.nodes, b.nodes) << what;
  EXPECT_EQ(a.raw_points, b.raw_points) << what;
  EXPECT_EQ(a.points, b.points) << what;
  EXPECT_EQ(a.covered_cells, b.covered_cells) << what;
  EXPECT_EQ(a.mean_m, b.mean_m) << what;
  EXPECT_EQ(a.p95_m, b.p95_m) << what;
}

/// The runs are independent of each other and of the threads: the rest, density and stress runs
/// (the cheap ones) of `p`, run again one at a time, each rendering on one thread, without the
/// other groups beside them, must come out exactly the same.
void expect_same_runs_serially(const PaperOptions& opt, const PaperResults& p, const std::string& work) {
  PaperOptions serial = opt;
  serial.threads = 1;
  serial.only = {"rest", "density", "stress"};
  serial.work_dir = work;
  const PaperResults s = run_paper_experiments(serial, {});
  ASSERT_EQ(p.rest.size(), s.rest.size());
  ASSERT_EQ(p.density.size(), s.density.size());
  ASSERT_EQ(p.stress.size(), s.stress.size());
  EXPECT_TRUE(s.trajectory.empty());
  EXPECT_TRUE(s.mapping_time.empty());
  for (std::size_t i = 0; i < p.rest.size(); ++i) {
    expect_same(p.rest[i].est, s.rest[i].est, "rest " + p.rest[i].method);
    EXPECT_EQ(p.rest[i].stats.std_m, s.rest[i].stats.std_m);
    EXPECT_EQ(p.rest[i].stats.max_jump_m, s.rest[i].stats.max_jump_m);
  }
  for (std::size_t i = 0; i < p.density.size(); ++i) {
    expect_same(p.density[i].base, s.density[i].base, "density base");
    expect_same(p.density[i].proposed, s.density[i].proposed, "density proposed");
    expect_same(p.density[i].proposed_no_thresholds, s.density[i].proposed_no_thresholds, "density, thresholds off");
    const mapping::Cloud &a = p.density[i].proposed_cloud, &b = s.density[i].proposed_cloud;
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      ASSERT_EQ(a[k].p, b[k].p) << k;
      ASSERT_EQ(std::make_tuple(a[k].r, a[k].g, a[k].b), std::make_tuple(b[k].r, b[k].g, b[k].b)) << k;
    }
  }
  for (std::size_t i = 0; i < p.stress.size(); ++i) {
    EXPECT_EQ(p.stress[i].base_ate_m, s.stress[i].base_ate_m) << p.stress[i].name;
    EXPECT_EQ(p.stress[i].proposed_ate_m, s.stress[i].proposed_ate_m) << p.stress[i].name;
    EXPECT_EQ(p.stress[i].proposed_smoothed_ate_m, s.stress[i].proposed_smoothed_ate_m) << p.stress[i].name;
    EXPECT_EQ(p.stress[i].proposed_ranges_ate_m, s.stress[i].proposed_ranges_ate_m) << p.stress[i].name;
    EXPECT_EQ(p.stress[i].ips_dropped, s.stress[i].ips_dropped) << p.stress[i].name;
  }
  // A partial run makes no report, and a group that does not exist is named.
  test::TempDir report;
  EXPECT_THROW(write_paper_report(s, report.str(), "partial"), Error);
  PaperOptions wrong = serial;
  wrong.only = {"nope"};
  EXPECT_NE(test::error_of<Error>([&] { run_paper_experiments(wrong, {}); }).find("'nope'"), std::string::npos);
}

TEST(PaperExperiment, QuickRunWritesEveryFigureAndTheReport) {
  test::TempDir out;
  PaperOptions opt;
  opt.quick = true;
  opt.work_dir = out.file("work");
  const PaperResults r = run_paper_experiments(opt, {});
  write_paper_report(r, out.str(), "fusionmap experiment paper --quick --out OUT");
  ASSERT_EQ(r.rest.size(), 3u);  // Base, proposed, and the base with a real camera's effects.
  ASSERT_EQ(r.trajectory.size(), 4u);
  ASSERT_EQ(r.density.size(), 1u);
  for (const RestRun& x : r.rest) {
    EXPECT_TRUE(std::isfinite(x.stats.std_m.x()) && x.stats.std_m.x() > 0) << x.method;
    EXPECT_GT(x.t.size(), 10u) << x.method;
  }
  for (const TrajectoryRun& t : r.trajectory) {
    std::printf("%s: base %.1f mm (mapper %.1f; 30 Hz %.1f), proposed %.1f mm (mapper %.1f), %d VO losses\n",
                t.setting.c_str(), 1e3 * t.base_ate_m, 1e3 * t.base_map_ate_m, 1e3 * t.base_30hz_ate_m,
                1e3 * t.proposed_ate_m, 1e3 * t.proposed_map_ate_m, t.base_losses);
    EXPECT_GT(t.base_ate_m, 0);
    EXPECT_GT(t.proposed_ate_m, 0);
    EXPECT_GT(t.proposed_map_ate_m, 0);  // The mapper ran on the first (only) seed,
    // and the base at 30 Hz on the fastest setting only (quick; the full run: on every setting),
    // with its mapper at 1 Hz.
    EXPECT_EQ(t.base_30hz_ate_m > 0, t.setting == "paper_v030_w078") << t.setting;
    EXPECT_EQ(t.base_30hz.empty(), t.setting != "paper_v030_w078") << t.setting;
    EXPECT_EQ(t.base_30hz_map_ate_m > 0, t.setting == "paper_v030_w078") << t.setting;
    EXPECT_EQ(t.base_30hz_vs_own_map_m >= 0, t.setting == "paper_v030_w078") << t.setting;
    EXPECT_FALSE(t.gt.empty());
  }
  // Measured (seed 1, 20 s): 167.4 against 18.3 mm at v 0.3 w 0.78 (9.1x).
  const TrajectoryRun& fastest = r.trajectory.back();
  EXPECT_EQ(fastest.setting, "paper_v030_w078");
  EXPECT_GT(fastest.base_ate_m, 3 * fastest.proposed_ate_m);
  // Measured: 48,279 against 74,562 points.
  EXPECT_GT(r.density[0].proposed.points, r.density[0].base.points);
  EXPECT_GT(r.density[0].proposed_no_thresholds.points, r.density[0].proposed.points);

  const nlohmann::json j = nlohmann::json::parse(test::read_file(out.file("results.json")));
  EXPECT_EQ(j["experiment_2_trajectory"]["runs"].size(), 4u);
  int full_rate_runs = 0;
  for (const nlohmann::json& t : j["experiment_2_trajectory"]["runs"]) full_rate_runs += t.contains("base_30hz_ate_m");
  EXPECT_EQ(full_rate_runs, 1) << "quick: the base at 30 Hz runs on the fastest setting";
  EXPECT_EQ(j["command"], "fusionmap experiment paper --quick --out OUT");
  EXPECT_TRUE(j["software"].contains("version"));
  expect_figures_recomputed(out.str(), j);
  // Beyond the paper: the smoother and the raw ranges on every run, and the two stress runs.
  for (const TrajectoryRun& t : r.trajectory) {
    EXPECT_GT(t.proposed_smoothed_ate_m, 0) << t.setting;
    EXPECT_GT(t.proposed_ranges_ate_m, 0) << t.setting;
  }
  ASSERT_EQ(r.stress.size(), 2u);
  for (const StressRun& s : r.stress) {
    std::printf("%s: base %.1f, proposed %.1f, smoothed %.1f, ranges %.1f mm; IPS %d of %d dropped\n", s.name.c_str(),
                1e3 * s.base_ate_m, 1e3 * s.proposed_ate_m, 1e3 * s.proposed_smoothed_ate_m,
                1e3 * s.proposed_ranges_ate_m, s.ips_dropped, s.ips_emissions);
    EXPECT_GT(s.ips_dropped, 0) << s.name;
  }
  EXPECT_GT(r.stress[1].ips_outliers, r.stress[0].ips_outliers);
  EXPECT_GT(r.stress[1].ips_dropped, r.stress[0].ips_dropped);
  const std::string md = test::read_file(out.file("results.md"));
  EXPECT_NE(md.find("83902 vs 188190"), std::string::npos) << md;
  // The verdicts: one per claim, the same in results.md and results.json, read from these runs.
  ASSERT_EQ(j["verdicts"].size(), 4u);
  EXPECT_NE(md.find("## Verdicts"), std::string::npos) << md;
  for (const nlohmann::json& v : j["verdicts"]) {
    EXPECT_NE(md.find("**" + v["verdict"].get<std::string>() + "**"), std::string::npos) << v.dump();
    EXPECT_NE(md.find(v["figure"].get<std::string>()), std::string::npos) << v.dump();
  }
  // Measured (seed 1, 20 s): the fused position std at rest 2.92 mm against the base's 0.90 mm.
  EXPECT_EQ(j["verdicts"][0]["verdict"], "not reproduced");
  EXPECT_EQ(j["verdicts"][1]["verdict"], "partly");  // Better on every setting, 3.0-9.1x against 9-36x.
  EXPECT_NE(md.find("at rest, position std"), std::string::npos) << md;
  EXPECT_NE(md.find("SE(3)-aligned"), std::string::npos) << md;
  EXPECT_NE(md.find("the paper's metric"), std::string::npos) << md;
  EXPECT_EQ(md.find("not complete: the time driven"), std::string::npos) << "an incomplete run is never given a time";
  // Experiment 3's second window comes after the fused heading was decided, and the base with the
  // thresholds off still makes few nodes at its 1 Hz.
  const DensityRun& d = r.density[0];
  EXPECT_GE(d.heading_decided_s, 0);
  EXPECT_LT(d.heading_decided_s, r.late_scan_start_s);
  EXPECT_GT(d.late_base.points, 0);
  EXPECT_GT(d.late_proposed.points, 0);
  EXPECT_LE(d.base_no_thresholds.nodes, 3u);
  EXPECT_GT(d.proposed_no_thresholds.nodes, 3 * d.base_no_thresholds.nodes);
  const std::string html = test::read_file(out.file("report.html"));
  int images = 0;
  for (std::size_t p = 0; (p = html.find("data:image/png;base64,", p)) != std::string::npos; ++p) ++images;
  EXPECT_EQ(images, 6);  // At rest x and y, the fastest trajectories, ATE bars, density, mapping time.
  // Experiment 4: one seed, both methods, in the JSON with the model's parameters.
  ASSERT_EQ(r.mapping_time.size(), 4u);
  EXPECT_TRUE(r.mapping_stress.empty());  // Not with quick.
  const nlohmann::json& m4 = j["experiment_4_mapping_time"];
  EXPECT_EQ(m4["runs"].size(), 4u);
  EXPECT_EQ(m4["model"]["coverage"], 0.95);
  EXPECT_EQ(m4["paper_s"]["base"], 158.0);
  for (const MappingTimeRun& m : r.mapping_time) {
    EXPECT_GT(m.reachable_cells, 10000) << m.method;
    EXPECT_GT(m.mapping_time_s, 0) << m.method;
  }
  {
    SCOPED_TRACE("experiment 4's runs");
    expect_mapping_time_runs(r.mapping_time, opt.mapping_model);
  }
  EXPECT_NE(md.find("mapping time, map complete"), std::string::npos) << md;
  EXPECT_NE(md.find("one lap plus its interventions"), std::string::npos) << md;
  EXPECT_NE(md.find("with the true odometry (never lost)"), std::string::npos) << md;
  EXPECT_NE(md.find("stays lost until it re-registers"), std::string::npos) << md;
  EXPECT_NE(html.find("The intervention model"), std::string::npos);
  // The 3D views: the scan's two maps and the fastest setting's proposed map, three.js inlined.
  ASSERT_EQ(r.views.size(), 3u);
  for (const viewer::MapView& v : r.views) {
    EXPECT_GT(v.points.size(), 10000u) << v.name;
    EXPECT_LE(v.points.size(), opt.view_points) << v.name;
    EXPECT_GT(v.grid.width, 0) << v.name;
  }
  EXPECT_NE(html.find("OrbitControls"), std::string::npos);
  std::printf("report.html: %.1f MB\n", html.size() / 1e6);
  EXPECT_LT(html.size(), 20u * 1000 * 1000);

  EXPECT_FALSE(std::filesystem::exists(out.file("work") + "/dataset")) << "the rendered datasets were left behind";
  expect_same_runs_serially(opt, r, out.file("work_serial"));
}

}  // namespace
}  // namespace fusionmap::experiment
