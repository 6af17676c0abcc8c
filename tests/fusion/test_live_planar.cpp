// fusionmap_node's planar engine (fusion/live_planar.hpp), fed a simulated run's bag message by
// message at its record times with the clock ticking at the output rate, as the node is fed when
// the bag is played: its map estimate must be `fuse --sorted`'s on the dataset, its odom estimate
// the same pipeline's without the IPS, and map -> odom -> base_link the map estimate.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

#include "core/error.hpp"
#include "fusion/live_fusion.hpp"
#include "fusion/live_planar.hpp"
#include "fusion/preprocess.hpp"
#include "fusion_test_util.hpp"
#include "io/rosbag.hpp"
#include "io/sensor_bag.hpp"
#include "test_util.hpp"

namespace fusionmap::fusion {
namespace {

using S = PlanarState;

struct PlanarCase {
  test::TempDir dir;
  Dataset dataset;
  FusionConfig cfg;
  std::string bag;
  YAML::Node params;
};

/// A simulated run written as a dataset and as the bag `sensors-to-bag --fusion-config` writes.
std::unique_ptr<PlanarCase> planar_case(const std::string& scenario, double duration_s, uint64_t seed) {
  auto c = std::make_unique<PlanarCase>();
  Scenario sc = test::builtin(scenario);
  sc.duration_s = duration_s;
  const SimulationResult sim = simulate(sc, seed);
  write_dataset(c->dir.file("sim"), sim.dataset);
  DatasetReadOptions ro;
  ro.groundtruth = false;
  c->dataset = read_dataset(c->dir.file("sim"), ro);  // As `fuse` reads it back.
  const std::string config = builtin_config_path("paper_robot.yaml");
  c->cfg = load_fusion_config(config);
  c->cfg.finalize();
  SensorBagOptions opt;
  opt.wheel_twist = wheel_twists(c->dataset, c->cfg);
  opt.imu_separate = true;
  c->bag = c->dir.file("sensors.bag");
  write_sensor_bag(c->dir.file("sim"), c->bag, opt);
  c->params = YAML::Load(fmt::format(R"(
engine: planar
fusion_config: {}
calibration: {}
wheels_topic: /odom
gyro_topic: /camera/gyro/sample
accel_topic: /camera/accel/sample
ips_topic: /hedge_pos_a
ips_stamp: device
)",
                                     config, c->dir.file("sim") + "/calibration.yaml"));
  return c;
}

struct Played {
  std::vector<LiveFusion::Output> outputs;
  std::vector<std::string> notices;
};

/// The bag's messages in record order, the clock ticking at `rate` between them (and `tail`
/// seconds after the last), every output the node would publish at each tick.
Played play(const std::string& bag_path, LiveFusion& live, double rate, double tail = 1.0) {
  const Bag bag = read_bag(bag_path);
  std::map<std::string, int> source_of;
  for (std::size_t i = 0; i < live.sources().size(); ++i) source_of[live.sources()[i].topic] = static_cast<int>(i);
  Played p;
  double tick = std::floor(bag.messages.front().t_record * rate) / rate;
  auto tick_to = [&](double t) {
    while (tick <= t) {
      live.check_clock(tick);
      LiveFusion::Output out;
      while (live.output(tick, out)) p.outputs.push_back(out);
      for (std::string& n : live.take_notices()) p.notices.push_back(std::move(n));
      tick += 1.0 / rate;
    }
  };
  for (const BagMessage& m : bag.messages) {
    tick_to(m.t_record);
    const BagConnection& c = bag.connections.at(m.connection);
    auto it = source_of.find(c.topic);
    if (it != source_of.end()) live.push(it->second, m.data, c.type, c.definition, m.t_record);
  }
  tick_to(bag.messages.back().t_record + tail);
  return p;
}

struct Gap {
  double max_m = 0.0, max_yaw = 0.0;
  long matched = 0, unmatched = 0;
};

/// Each output against fuse's sample at the same time.
Gap compare(const std::vector<LiveFusion::Output>& outs, bool map, const std::vector<FusedSample>& fused) {
  std::map<long, const FusedSample*> by_time;
  for (const FusedSample& f : fused) by_time[std::lround(f.t * 1e6)] = &f;
  Gap g;
  for (const LiveFusion::Output& o : outs) {
    if (map && !o.has_map) continue;
    const LiveFusion::Estimate& e = map ? o.map_base : o.odom_base;
    auto it = by_time.find(std::lround(e.t * 1e6));
    if (it == by_time.end()) {
      ++g.unmatched;
      continue;
    }
    ++g.matched;
    const FusedSample& f = *it->second;
    g.max_m = std::max(g.max_m, std::hypot(e.x[0] - f.x[S::kX], e.x[1] - f.x[S::kY]));
    g.max_yaw = std::max(g.max_yaw, std::abs(wrap_angle(e.x[5] - f.x[S::kYaw])));
  }
  return g;
}

TEST(LivePlanar, TheNodesEstimatesAreFuseSortedOnTheDataset) {
  const auto c = planar_case("paper_v030_w078", 25.0, 1);
  LiveFusion live(c->params, "planar params", "/fusionmap_node");
  ASSERT_TRUE(live.has_map());
  const Played p = play(c->bag, live, live.frequency());
  for (const std::string& line : live.report()) std::printf("  %s\n", line.c_str());

  RunOptions sorted;
  sorted.arrival_order = false;
  const FusionRun global = run_fusion(c->dataset, c->cfg, sorted);
  FusionConfig no_ips = c->cfg;
  no_ips.ips.enabled = false;
  no_ips.ips_heading.enabled = false;
  no_ips.initialize_from_ips = false;
  no_ips.heading_hypotheses = 1;
  no_ips.finalize();
  const FusionRun local = run_fusion(c->dataset, no_ips, sorted);

  // hedge_pos_a carries the fix's time in whole milliseconds (timestamp_ms): the bag holds the
  // dataset's fix times rounded to 1 ms. Against the dataset as the bag carries it, the node must
  // be fuse exactly; against the dataset itself the rounding alone makes the difference.
  Dataset as_carried = c->dataset;
  for (IpsFix& f : as_carried.ips) f.time_since_emission_s = f.t - std::llround(f.t_measured() * 1000.0) * 1e-3;
  const FusionRun carried = run_fusion(as_carried, c->cfg, sorted);

  const Gap gm = compare(p.outputs, true, carried.filtered);
  const Gap gd = compare(p.outputs, true, global.filtered);
  const Gap go = compare(p.outputs, false, local.filtered);
  std::printf("map estimate: %ld outputs against fuse --sorted's %zu on the fixes as the bag carries them (1 ms): "
              "largest gap %.3g mm, %.3g mrad (%ld unmatched)\n",
              gm.matched, carried.filtered.size(), gm.max_m * 1e3, gm.max_yaw * 1e3, gm.unmatched);
  std::printf("map estimate against fuse --sorted on the dataset itself: largest gap %.3g mm, %.3g mrad\n",
              gd.max_m * 1e3, gd.max_yaw * 1e3);
  // fuse's default feeds measurements in arrival order: a fix is in the outputs after its
  // arrival, not after its time, so the node (which waits output_lag for it) differs where a fix
  // moves the estimate. For the record, not a bound.
  const Gap ga = compare(p.outputs, true, run_fusion(c->dataset, c->cfg, RunOptions{}).filtered);
  std::printf("map estimate against fuse in arrival order (its default): largest gap %.3g mm\n", ga.max_m * 1e3);
  std::printf("odom estimate: %ld outputs against fuse --sorted without the IPS (%zu), largest gap %.3g mm, %.3g mrad\n",
              go.matched, local.filtered.size(), go.max_m * 1e3, go.max_yaw * 1e3);
  // Every fuse output but those after the bag's last message is published.
  EXPECT_GE(gm.matched, static_cast<long>(global.filtered.size()) - 2);
  EXPECT_EQ(gm.unmatched, 0);
  EXPECT_LT(gm.max_m, 1e-9);
  EXPECT_LT(gm.max_yaw, 1e-9);
  EXPECT_LT(gd.max_m, 3e-3) << "the 1 ms rounding of timestamp_ms should cost a millimetre or so, not more";
  EXPECT_GE(go.matched, static_cast<long>(local.filtered.size()) - 2);
  EXPECT_LT(go.max_m, 1e-9);
  EXPECT_LT(go.max_yaw, 1e-9);

  // REP-105: map -> odom composed with odom -> base_link is the map estimate.
  double compose = 0.0;
  for (const LiveFusion::Output& o : p.outputs) {
    if (!o.has_map) continue;
    const Eigen::Isometry3d T_map_odom = Eigen::Translation3d(o.T_map_odom[0], o.T_map_odom[1], o.T_map_odom[2]) *
                                         Eigen::Quaterniond(o.T_map_odom[6], o.T_map_odom[3], o.T_map_odom[4], o.T_map_odom[5]);
    const Eigen::Vector3d p_odom(o.odom_base.x[0], o.odom_base.x[1], o.odom_base.x[2]);
    const Eigen::Vector3d p_map(o.map_base.x[0], o.map_base.x[1], o.map_base.x[2]);
    compose = std::max(compose, (T_map_odom * p_odom - p_map).norm());
  }
  std::printf("map -> odom -> base_link against the map estimate: %.3g m\n", compose);
  EXPECT_LT(compose, 1e-9);
}

TEST(LivePlanar, ParameterProblemsAreNamedAllAtOnce) {
  const YAML::Node bad = YAML::Load(R"(
engine: planar
wheels_topic: /odom
imu_topic: /imu
gyro_topic: /gyro
ips_stamp: sometimes
output_lag: -1
odom0: /odom
)");
  try {
    read_planar_node_params(bad, "bad.yaml", "/fusionmap_node");
    FAIL() << "accepted";
  } catch (const ConfigErrors& e) {
    const std::string what = e.what();
    std::printf("%s\n", what.c_str());
    for (const char* key : {"fusion_config", "calibration", "ips_stamp", "output_lag", "odom0", "imu_topic"}) {
      EXPECT_NE(what.find(key), std::string::npos) << key;
    }
  }
}

TEST(LivePlanar, AClockThatGoesBackRestartsTheEstimates) {
  const auto c = planar_case("paper_v030_w078", 8.0, 2);
  LiveFusion live(c->params, "planar params", "/fusionmap_node");
  const Played first = play(c->bag, live, live.frequency());
  const Played second = play(c->bag, live, live.frequency());  // The bag again: the clock jumps back 9 s.
  bool restarted = false;
  for (const std::string& n : second.notices) restarted |= n.find("clock went back") != std::string::npos;
  EXPECT_TRUE(restarted);
  ASSERT_FALSE(first.outputs.empty());
  ASSERT_EQ(first.outputs.size(), second.outputs.size()) << "the second play must give the first one's outputs";
  EXPECT_EQ(first.outputs.back().map_base.x, second.outputs.back().map_base.x);
}

}  // namespace
}  // namespace fusionmap::fusion
