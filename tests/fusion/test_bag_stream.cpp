// BagFusionStream, the message-by-message form of fuse_bag that the ROS node runs: fed a bag's
// messages in any arrival order within history_length, it ends where fuse_bag does.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "fusion/bag_stream.hpp"
#include "fusion/config.hpp"
#include "test_util.hpp"

namespace fusionmap::fusion {

namespace {

using test::kTest2Bag;

struct Arrival {
  double t;               ///< When it arrives, s.
  int source;
  const BagMessage* msg;
};

/// The bag's messages on the configured topics, each arriving `delay(rng)` seconds after it was
/// recorded, in arrival order.
template <class Delay>
std::vector<Arrival> arrivals(const Bag& bag, const BagFusionStream& s, Delay delay, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<Arrival> out;
  for (const SourceRef& ref : s.sources()) {
    for (const BagMessage* m : bag.on_topic(ref.source->topic)) out.push_back({m->t_record + delay(rng), ref.sensor, m});
  }
  std::stable_sort(out.begin(), out.end(), [](const Arrival& a, const Arrival& b) { return a.t < b.t; });
  return out;
}

void play(const Bag& bag, BagFusionStream& s, const std::vector<Arrival>& in) {
  for (const Arrival& a : in) {
    const BagConnection& c = bag.connections.at(a.msg->connection);
    s.push(a.source, {a.msg->data, c.type, c.definition, a.msg->t_record});
  }
  s.flush();
}

}  // namespace

TEST(BagStream, AnyArrivalOrderWithinTheHistoryEndsWhereFuseBagDoes) {
  const BagFusionConfig cfg = load_bag_fusion_config(builtin_config_path("robot_localization_test2.yaml"));
  const Bag bag = read_bag(kTest2Bag);
  const BagFusionRun batch = fuse_bag(bag, cfg);
  for (uint32_t seed : {1u, 2u, 3u}) {
    BagFusionStream s(cfg);
    // Up to 0.3 s of transport delay per message: topics overtake each other by up to 0.3 s.
    std::uniform_real_distribution<double> d(0.0, 0.3);
    const auto in = arrivals(bag, s, d, seed);
    play(bag, s, in);
    ASSERT_TRUE(s.started());
    const BagFusionRun r = s.summary();
    EXPECT_EQ(r.messages, batch.messages);
    EXPECT_DOUBLE_EQ(r.final_time, batch.final_time);
    EXPECT_LT((r.final_state - batch.final_state).cwiseAbs().maxCoeff(), 1e-9) << "seed " << seed;
    EXPECT_LT((r.final_covariance - batch.final_covariance).cwiseAbs().maxCoeff(), 1e-9) << "seed " << seed;
    long replays = 0, too_old = 0;
    for (const auto& st : r.stats) {
      replays += st.replays;
      too_old += st.too_old;
    }
    EXPECT_GT(replays, 100) << "the delays must really reorder the input";
    EXPECT_EQ(too_old, 0);
  }
}

TEST(BagStream, ArrivalsLaterThanTheHistoryAreCountedTooOld) {
  BagFusionConfig cfg = load_bag_fusion_config(builtin_config_path("robot_localization_test2.yaml"));
  cfg.history_length = 0.1;
  const Bag bag = read_bag(kTest2Bag);
  BagFusionStream s(cfg);
  // Every tenth message 0.5 s late: beyond the 0.1 s the history keeps.
  int n = 0;
  const auto in = arrivals(bag, s, [&](std::mt19937&) { return (n++ % 10 == 0) ? 0.5 : 0.0; }, 1);
  play(bag, s, in);
  long too_old = 0, accepted = 0;
  for (const auto& st : s.summary().stats) {
    too_old += st.too_old;
    accepted += st.accepted;
  }
  EXPECT_GT(too_old, 400);
  EXPECT_GT(accepted, 10000);
  EXPECT_TRUE(s.state().allFinite());
}

TEST(BagStream, AShortInputStartsTheFilterAtItsEnd) {
  const BagFusionConfig cfg = load_bag_fusion_config(builtin_config_path("robot_localization_test2.yaml"));
  const Bag bag = read_bag(kTest2Bag);
  BagFusionStream s(cfg);
  const BagMessage* m = bag.on_topic("/imu/data").front();
  const BagConnection& c = bag.connections.at(m->connection);
  s.push(1, {m->data, c.type, c.definition, m->t_record});
  EXPECT_FALSE(s.started()) << "one message spans no time: it is held";
  EXPECT_EQ(s.held(), 3u);  // orientation, rates, accelerations
  s.flush();
  ASSERT_TRUE(s.started());
  EXPECT_NEAR(s.time(), ros::decode_imu(m->data).header.stamp, 1e-9);
  EXPECT_THROW(s.push(7, {m->data, c.type, c.definition, m->t_record}), Error);
  try {
    s.push(0, {m->data, c.type, c.definition, m->t_record});  // An IMU message on the odometry source.
    ADD_FAILURE() << "a message of the wrong type must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/jackal_velocity_controller/odom has a message of type sensor_msgs/Imu, not "
                                         "nav_msgs/Odometry"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace fusionmap::fusion
