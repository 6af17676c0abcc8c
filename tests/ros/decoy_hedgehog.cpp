// Test helper for node_rep105.sh: copies a bag and adds a second Marvelmind hedgehog on its
// hedge_pos_a topic, standing still at (1, 1, 0.3) m with another address, at 5 Hz over the bag's
// span: the fixes a node must not fuse into the robot's position.
//   decoy_hedgehog IN.bag OUT.bag ADDRESS
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "core/error.hpp"
#include "io/ros_msgs.hpp"
#include "io/rosbag.hpp"
#include "io/rosbag_writer.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: decoy_hedgehog IN.bag OUT.bag ADDRESS\n");
    return 2;
  }
  try {
    using namespace fusionmap;
    Bag bag = read_bag(argv[1]);
    uint32_t hedge = 0;
    for (const auto& [id, c] : bag.connections)
      if (c.type == "marvelmind_nav/hedge_pos_a") hedge = id;
    if (hedge == 0 || bag.messages.empty()) throw Error("no hedge_pos_a connection in the bag");
    const double t0 = bag.messages.front().t_record, t1 = bag.messages.back().t_record;
    std::vector<BagMessage> out;
    std::size_t k = 0;
    for (double t = t0 + 0.1; t < t1; t += 0.2) {
      while (k < bag.messages.size() && bag.messages[k].t_record <= t) out.push_back(bag.messages[k++]);
      ros::HedgePos h;
      h.address = static_cast<uint8_t>(std::atoi(argv[3]));
      h.timestamp_ms = static_cast<int64_t>(t * 1000.0);
      h.x_m = 1.0;
      h.y_m = 1.0;
      h.z_m = 0.3;
      h.flags = 0x02;
      out.push_back({hedge, t, ros::encode(h)});
    }
    while (k < bag.messages.size()) out.push_back(bag.messages[k++]);
    bag.messages = std::move(out);
    write_bag(argv[2], bag);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "decoy_hedgehog: %s\n", e.what());
    return 1;
  }
  return 0;
}
