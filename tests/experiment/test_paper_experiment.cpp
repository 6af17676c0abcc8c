// `fusionmap experiment paper --quick` end to end: the three experiments run on one seed, and the
// report, results.json and results.md are written with every figure; the fused odometry beats the
// 1 Hz visual odometry at the fastest setting and the 10 Hz map has more points.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "experiment/paper_experiment.hpp"
#include "test_util.hpp"

namespace fusionmap::experiment {
namespace {

TEST(PaperExperiment, QuickRunWritesEveryFigureAndTheReport) {
  test::TempDir out;
  PaperOptions opt;
  opt.quick = true;
  opt.work_dir = out.file("work");
  const PaperResults r = run_paper_experiments(opt, {});
  write_paper_report(r, out.str(), "fusionmap experiment paper --quick --out OUT");
  ASSERT_EQ(r.rest.size(), 2u);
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
    EXPECT_GT(t.base_30hz_ate_m, 0);     // and the base at 30 Hz.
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
  EXPECT_EQ(j["command"], "fusionmap experiment paper --quick --out OUT");
  EXPECT_TRUE(j["software"].contains("version"));
  const std::string md = test::read_file(out.file("results.md"));
  EXPECT_NE(md.find("83902 vs 188190"), std::string::npos) << md;
  const std::string html = test::read_file(out.file("report.html"));
  int images = 0;
  for (std::size_t p = 0; (p = html.find("data:image/png;base64,", p)) != std::string::npos; ++p) ++images;
  EXPECT_EQ(images, 5);  // At rest x and y, the fastest trajectories, ATE bars, density.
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
}

}  // namespace
}  // namespace fusionmap::experiment
