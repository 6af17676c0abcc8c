// The live node's library side (fusion/live_fusion.hpp, fusion/output_policy.hpp), fed message by
// message as the node would be: outputs keep coming through a gap and stop when the inputs do; a
// /tf_static that arrives after the first IMU message changes nothing; the clock going back
// restarts the estimates; set_pose moves them; a hedgehog of another address is not fused.
#include <gtest/gtest.h>

#include <cmath>

#include "fusion/bag_fusion.hpp"
#include "fusion/bag_stream.hpp"
#include "fusion/live_fusion.hpp"
#include "fusion/output_policy.hpp"
#include "fusion/rep105.hpp"
#include "fusion/rl_params.hpp"
#include "fusion/source_health.hpp"
#include "fusion_test_util.hpp"
#include "io/ros_msgs.hpp"
#include "io/sensor_bag.hpp"
#include "test_util.hpp"

namespace fusionmap::fusion {

namespace {

/// The paper robot's simulated run as its drivers' bag, and the paper node's parameters.
struct RobotBag {
  Bag bag;
  YAML::Node params;
};

/// `wheel_gain` multiplies the encoder counts (a wrong ticks_per_rev or a corrupt driver).
RobotBag robot_bag(double wheel_gain = 1.0) {
  Scenario sc = test::builtin("paper_v030_w078");
  sc.duration_s = 15.0;
  SimulationResult sim = simulate(sc, 6);
  for (auto& w : sim.dataset.wheels) {
    w.left *= wheel_gain;
    w.right *= wheel_gain;
  }
  test::TempDir dir;
  write_dataset(dir.file("sim"), sim.dataset);
  write_sensor_bag(dir.file("sim"), dir.file("sensors.bag"));
  return {read_bag(dir.file("sensors.bag")), YAML::LoadFile(builtin_config_path("fusionmap_node_paper.yaml"))};
}

/// Plays the bag's messages into the node's library, /tf_static after `tf_after` messages (never
/// when negative), in record order.
void play(const Bag& bag, LiveFusion& live, long tf_after) {
  std::map<std::string, int> source_of;
  for (std::size_t i = 0; i < live.sources().size(); ++i) source_of[live.sources()[i].topic] = static_cast<int>(i);
  std::vector<const BagMessage*> tf;
  long n = 0;
  for (const BagMessage& m : bag.messages) {
    const BagConnection& c = bag.connections.at(m.connection);
    if (c.topic == "/tf_static") {
      tf.push_back(&m);
      continue;
    }
    if (n++ == tf_after) {
      for (const BagMessage* t : tf) live.add_static_transforms(t->data);
    }
    auto it = source_of.find(c.topic);
    if (it != source_of.end()) live.push(it->second, m.data, c.type, c.definition, m.t_record);
  }
}

bool contains(const std::vector<std::string>& lines, const std::string& text) {
  for (const std::string& l : lines)
    if (l.find(text) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(OutputPolicy, PredictsThroughAGapAndStopsWhenTheInputsDo) {
  OutputPolicy p({0.1, false, 2.0});
  EXPECT_EQ(p.at(10.0, 10.02), std::optional<double>(10.0)) << "new data: at its time";
  EXPECT_FALSE(p.at(10.0, 10.05)) << "nothing new, within sensor_timeout";
  EXPECT_EQ(p.at(10.0, 10.3), std::optional<double>(10.3)) << "nothing new past sensor_timeout: predicted to now";
  EXPECT_FALSE(p.at(10.2, 10.25)) << "a measurement older than the last output is not published back in time";
  EXPECT_EQ(p.at(10.2, 10.4), std::optional<double>(10.4)) << "still nothing newer: predicted on";
  EXPECT_EQ(p.at(11.9, 11.95), std::optional<double>(11.9));
  EXPECT_FALSE(p.at(11.9, 14.0)) << "2.1 s without a measurement: stopped";
  ASSERT_TRUE(p.take_notice());
  EXPECT_EQ(p.at(14.1, 14.12), std::optional<double>(14.1)) << "inputs back";
  EXPECT_NE(p.take_notice()->find("back"), std::string::npos);
  // A clock far ahead of the stamps (a bag without its clock): at the stamps, never predicted.
  EXPECT_EQ(p.at(20.0, 1e9), std::optional<double>(20.0));
  EXPECT_NE(p.take_notice()->find("ahead"), std::string::npos);
  EXPECT_FALSE(p.at(20.0, 1e9 + 0.5));
  EXPECT_FALSE(p.take_notice()) << "between two measurements on that clock: no stop reported";
  OutputPolicy now({0.1, true, 2.0});
  EXPECT_EQ(now.at(10.0, 10.04), std::optional<double>(10.04)) << "predict_to_current_time";
}

TEST(SourceHealth, RatesAndWarnings) {
  SourceHealthMonitor m({"/odom", "/imu", "/ips"}, {5.0, 2.0, 0.2, 0.1});
  for (int k = 0; k < 500; ++k) m.received(0, 0.02 * k);  // 50 Hz for 10 s.
  for (int k = 0; k < 100; ++k) m.received(1, 0.01 * k);  // 100 Hz, stopped at 1 s.
  std::vector<SensorStats> stats(3);
  stats[0].accepted = 500;
  stats[1].accepted = 60;
  stats[1].rejected_gate = 40;
  const std::vector<SourceHealth> h = m.report(10.0, stats);
  ASSERT_EQ(h.size(), 3u);
  EXPECT_EQ(h[0].level, HealthLevel::kOk);
  EXPECT_NEAR(h[0].rate_hz, 50.0, 0.5);
  EXPECT_EQ(h[0].message, "50.0 Hz");
  EXPECT_EQ(h[1].level, HealthLevel::kWarn);
  EXPECT_NE(h[1].message.find("no message for 9.0 s"), std::string::npos) << h[1].message;
  EXPECT_EQ(h[1].rate_hz, 0.0);
  EXPECT_EQ(h[2].message, "no message yet");
  // Mostly gated, while still arriving.
  const std::vector<SourceHealth> early = m.report(1.0, stats);
  EXPECT_NE(early[1].message.find("40 % of its measurements gated"), std::string::npos) << early[1].message;
  m.reset();
  EXPECT_EQ(m.report(10.0, stats)[0].message, "no message yet");
}

TEST(LiveFusion, ALateTfStaticChangesNothing) {
  const RobotBag r = robot_bag();
  LiveFusion early(r.params, "paper", "/fusionmap_node"), late(r.params, "paper", "/fusionmap_node");
  play(r.bag, early, 0);
  play(r.bag, late, 100);  // 100 messages (0.4 s) before the IMU's mounting arrives.
  const std::vector<std::string> notices = late.take_notices();
  EXPECT_TRUE(contains(notices, "holding the input")) << ::testing::PrintToString(notices);
  EXPECT_TRUE(contains(notices, "once /tf_static placed their sensors")) << ::testing::PrintToString(notices);
  LiveFusion::Estimate a, b;
  ASSERT_TRUE(early.estimate(a));
  ASSERT_TRUE(late.estimate(b));
  EXPECT_EQ(a.t, b.t);
  for (int i = 0; i < 15; ++i) EXPECT_NEAR(a.x[i], b.x[i], 1e-9) << i;
  EXPECT_TRUE(contains(late.report(), "camera_imu_optical_frame'): mounting from /tf_static"));
  // Never placed: after mounting_wait (1 s) the identity applies, and the report says why.
  LiveFusion never(r.params, "paper", "/fusionmap_node");
  play(r.bag, never, -1);
  EXPECT_TRUE(contains(never.take_notices(), "did not arrive in time"));
  EXPECT_TRUE(contains(never.report(), "/tf_static did not place it in time"));
  // /diagnostics: each source, then the estimates.
  const std::vector<LiveFusion::Status> st = early.status(15.1);
  ASSERT_EQ(st.size(), 5u) << "3 sources, the odom and the map estimates";
  EXPECT_EQ(st[0].name, "fusionmap_node: /odom");
  EXPECT_EQ(st[0].level, 0) << st[0].message;
  EXPECT_EQ(st[3].name, "fusionmap_node: odom estimate");
  EXPECT_EQ(st[4].name, "fusionmap_node: map estimate");
  EXPECT_EQ(early.status(20.0)[0].level, 1) << "silent for 5 s";
}

// The state checks run live as fuse-bag runs them: wheels reporting 30x their speed (up to 9 m/s;
// the limit is 5 m/s) make the odom estimate unhealthy. The node says so in its log (a notice),
// on /diagnostics (ERROR while it fails, WARN with the count once it passes again), and fuse-bag
// finds the same failure on the same bag.
TEST(LiveFusion, TheStateChecksFailLiveAsInFuseBag) {
  const RobotBag good = robot_bag();
  LiveFusion ok(good.params, "paper", "/fusionmap_node");
  play(good.bag, ok, 0);
  for (const LiveFusion::Status& st : ok.status(15.0)) {
    if (st.name.find("estimate") != std::string::npos) EXPECT_EQ(st.level, 0) << st.name << ": " << st.message;
  }
  EXPECT_FALSE(contains(ok.take_notices(), "unhealthy"));

  const RobotBag fast = robot_bag(30.0);
  LiveFusion live(fast.params, "paper", "/fusionmap_node");
  play(fast.bag, live, 0);
  const std::vector<std::string> notices = live.take_notices();
  EXPECT_TRUE(contains(notices, "unhealthy at t = ")) << ::testing::PrintToString(notices);
  EXPECT_TRUE(contains(notices, "speed")) << ::testing::PrintToString(notices);
  int level = 0;
  for (const LiveFusion::Status& st : live.status(15.0)) {
    if (st.name != "fusionmap_node: odom estimate") continue;
    level = st.level;
    EXPECT_NE(st.message.find(st.level == 2 ? "unhealthy" : "health failures so far"), std::string::npos) << st.message;
    EXPECT_NE(st.message.find("speed"), std::string::npos) << st.message;
  }
  EXPECT_GE(level, 1) << "the odom estimate's failures must show on /diagnostics";
  const Rep105Run offline = fuse_bag_rep105(fast.bag, read_rl_params(fast.params, "paper").fusion);
  ASSERT_FALSE(offline.local.health.events.empty()) << "fuse-bag's odom estimate must fail too";
  EXPECT_EQ(offline.local.health.events.front().issue, HealthIssue::kSpeed);
}

TEST(LiveFusion, TheClockGoingBackRestartsAndSetPoseMoves) {
  const RobotBag r = robot_bag();
  LiveFusion live(r.params, "paper", "/fusionmap_node");
  play(r.bag, live, 0);
  LiveFusion::Estimate e;
  ASSERT_TRUE(live.estimate(e));
  live.set_pose("odom", e.t, {1.0, 2.0, 0.0, 0.0, 0.0, std::sin(0.25), std::cos(0.25)}, {1e-4, 1e-4, 1e-4, 1e-4,
                                                                                          1e-4, 1e-4});
  LiveFusion::Estimate moved;
  ASSERT_TRUE(live.estimate(moved));
  EXPECT_NEAR(moved.x[0], 1.0, 1e-6);
  EXPECT_NEAR(moved.x[1], 2.0, 1e-6);
  EXPECT_NEAR(moved.x[5], 0.5, 1e-6);
  EXPECT_THROW(live.set_pose("elsewhere", e.t, {0, 0, 0, 0, 0, 0, 1}, {1, 1, 1, 1, 1, 1}), Error);
  EXPECT_THROW(live.set_pose("odom", e.t - 5.0, {0, 0, 0, 0, 0, 0, 1}, {1, 1, 1, 1, 1, 1}), Error)
      << "older than the history";
  EXPECT_FALSE(live.check_clock(e.t));
  EXPECT_FALSE(live.check_clock(e.t + 1.0));
  EXPECT_TRUE(live.check_clock(e.t - 10.0)) << "a bag played again with --loop";
  EXPECT_TRUE(contains(live.take_notices(), "the clock went back"));
  EXPECT_FALSE(live.estimate(e)) << "restarted: nothing fused yet";
  play(r.bag, live, 0);
  EXPECT_TRUE(live.estimate(e)) << "the second loop is fused, not refused as too old";
}

TEST(LiveFusion, AnotherHedgehogsFixesAreNotFused) {
  RobotBag r = robot_bag();
  r.params["ips0_address"] = 7;  // The simulated hedgehog is 5.
  const RlParams p = read_rl_params(r.params, "paper");
  const BagFusionRun run = fuse_bag(r.bag, p.fusion);
  EXPECT_EQ(run.ips_other_address, static_cast<long>(r.bag.on_topic("/hedge_pos_a").size()));
  r.params["ips0_address"] = 5;
  EXPECT_EQ(fuse_bag(r.bag, read_rl_params(r.params, "paper").fusion).ips_other_address, 0);
}

}  // namespace fusionmap::fusion
