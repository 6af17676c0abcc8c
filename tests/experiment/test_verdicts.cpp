// The report's verdicts (experiment/verdicts.hpp) on made-up results whose answer is known: each
// rule's three outcomes, and no verdict for a group that did not run.
#include <gtest/gtest.h>

#include "experiment/verdicts.hpp"

namespace fusionmap::experiment {
namespace {

constexpr int kSeeds = 5;
// Seed-to-seed wobble, +-10 %.
double wobble(int k) { return 1.0 + 0.05 * (k - 2); }

PaperResults rest_results(double base_std_m, double proposed_std_m) {
  PaperResults r;
  for (int k = 0; k < kSeeds; ++k) {
    for (const auto& [method, s] : {std::pair{"base", base_std_m}, std::pair{"proposed", proposed_std_m}}) {
      RestRun x;
      x.method = method;
      x.seed = static_cast<uint64_t>(k + 1);
      x.stats.std_m = Eigen::Vector3d(s, s, 0) * wobble(method[0] == 'b' ? k : 4 - k);
      r.rest.push_back(x);
    }
  }
  return r;
}

PaperResults trajectory_results(const std::vector<double>& ratios) {
  PaperResults r;
  for (std::size_t s = 0; s < ratios.size(); ++s) {
    for (int k = 0; k < kSeeds; ++k) {
      TrajectoryRun t;
      t.setting = "setting" + std::to_string(s);
      t.v_mps = 0.15 * (s + 1);
      t.w_radps = 0.39;
      t.seed = static_cast<uint64_t>(k + 1);
      t.proposed_ate_m = 0.015 * wobble(k);
      t.base_ate_m = ratios[s] * 0.015 * wobble(4 - k);
      r.trajectory.push_back(t);
    }
  }
  return r;
}

PaperResults density_results(const std::vector<double>& ratio_per_seed) {
  PaperResults r;
  for (std::size_t k = 0; k < ratio_per_seed.size(); ++k) {
    DensityRun d;
    d.seed = k + 1;
    d.base.points = 50000;
    d.base.nodes = 3;
    d.proposed.points = static_cast<long>(50000 * ratio_per_seed[k]);
    d.proposed.nodes = 5;
    d.late_base.points = 50000;
    d.late_proposed.points = 60000;
    r.density.push_back(d);
  }
  return r;
}

PaperResults mapping_results(double base_s, bool base_done, double proposed_s, bool proposed_done) {
  PaperResults r;
  r.mapping_model.max_laps = 2;
  for (int k = 0; k < kSeeds; ++k) {
    for (const auto& [method, t, done] : {std::tuple{"proposed", proposed_s, proposed_done}, std::tuple{"base", base_s, base_done}}) {
      MappingTimeRun m;
      m.method = method;
      m.seed = static_cast<uint64_t>(k + 1);
      m.data_done = done;
      m.data_time_s = done ? t * wobble(k) : 0.0;
      m.simulated_s = done ? t * wobble(k) + 10 : t;
      r.mapping_time.push_back(m);
    }
  }
  return r;
}

Outcome only(const PaperResults& r) {
  const std::vector<Verdict> v = paper_verdicts(r);
  EXPECT_EQ(v.size(), 1u);
  return v.empty() ? Outcome::kNot : v.front().outcome;
}

TEST(Verdicts, AtRestTheSteadierMethodDecides) {
  EXPECT_EQ(only(rest_results(0.004, 0.002)), Outcome::kReproduced);
  EXPECT_EQ(only(rest_results(0.0006, 0.002)), Outcome::kNot);
  // Per seed one way on some and the other way on others: the interval holds 1.
  PaperResults mixed = rest_results(0.002, 0.002);
  for (RestRun& x : mixed.rest) {
    if (x.method == "base") x.stats.std_m *= (x.seed % 2 ? 1.6 : 0.6);
  }
  EXPECT_EQ(only(mixed), Outcome::kPartly);
}

TEST(Verdicts, TrajectoryNeedsEverySettingBetterAndThePapersRangeForReproduced) {
  EXPECT_EQ(only(trajectory_results({12, 15, 20, 30})), Outcome::kReproduced);
  const std::vector<Verdict> partly = paper_verdicts(trajectory_results({4, 10.8, 18, 19}));
  ASSERT_EQ(partly.size(), 1u);
  EXPECT_EQ(partly[0].outcome, Outcome::kPartly);
  EXPECT_NE(partly[0].why.find("1 of 4 settings"), std::string::npos) << partly[0].why;
  EXPECT_NE(partly[0].why.find("grows"), std::string::npos) << partly[0].why;
  EXPECT_EQ(only(trajectory_results({0.9, 15, 20, 30})), Outcome::kNot);
}

TEST(Verdicts, DensityNeedsThePapersFactorInsideTheInterval) {
  EXPECT_EQ(only(density_results({2.0, 2.2, 2.4, 2.1, 2.3})), Outcome::kReproduced);
  EXPECT_EQ(only(density_results({1.5, 1.55, 1.6, 1.5, 1.45})), Outcome::kPartly);
  // Our 5-seed measurement's shape: more points on 2 seeds, fewer on 3.
  const std::vector<Verdict> v = paper_verdicts(density_results({1.55, 0.7, 0.68, 1.5, 0.69}));
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].outcome, Outcome::kNot);
  EXPECT_NE(v[0].why.find("holds 1"), std::string::npos) << v[0].why;
  EXPECT_NE(v[0].why.find("outside"), std::string::npos) << v[0].why;
  EXPECT_NE(v[0].figure.find("more on 2 of 5"), std::string::npos) << v[0].figure;
}

TEST(Verdicts, MappingTimeNeverTakesAnIncompleteRunForATime) {
  EXPECT_EQ(only(mapping_results(158.0, true, 110.4, true)), Outcome::kReproduced);
  EXPECT_EQ(only(mapping_results(400.0, true, 100.0, true)), Outcome::kPartly);
  const std::vector<Verdict> censored = paper_verdicts(mapping_results(170.0, false, 42.0, true));
  ASSERT_EQ(censored.size(), 1u);
  EXPECT_EQ(censored[0].outcome, Outcome::kPartly);
  EXPECT_NE(censored[0].figure.find("not complete within 2 laps on 5 of 5"), std::string::npos) << censored[0].figure;
  EXPECT_NE(censored[0].figure.find("over "), std::string::npos) << censored[0].figure;
  EXPECT_EQ(only(mapping_results(170.0, true, 42.0, false)), Outcome::kNot);
}

TEST(Verdicts, OneVerdictPerGroupThatRanInTheTablesAndTheJson) {
  const PaperResults none;
  EXPECT_TRUE(paper_verdicts(none).empty());
  PaperResults all = rest_results(0.004, 0.002);
  all.trajectory = trajectory_results({12, 15, 20, 30}).trajectory;
  all.density = density_results({2.0, 2.2, 2.4, 2.1, 2.3}).density;
  all.mapping_time = mapping_results(158.0, true, 110.4, true).mapping_time;
  const std::vector<Verdict> v = paper_verdicts(all);
  ASSERT_EQ(v.size(), 4u);
  const std::string md = verdicts_markdown(v);
  EXPECT_EQ(std::count(md.begin(), md.end(), '\n'), 6);  // Header, rule, four rows.
  const nlohmann::json j = verdicts_json(v);
  ASSERT_EQ(j.size(), 4u);
  for (std::size_t i = 0; i < v.size(); ++i) {
    EXPECT_EQ(j[i]["verdict"], to_string(v[i].outcome));
    EXPECT_NE(md.find("**" + to_string(v[i].outcome) + "**"), std::string::npos);
  }
}

}  // namespace
}  // namespace fusionmap::experiment
