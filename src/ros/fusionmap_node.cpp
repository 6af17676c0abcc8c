// fusionmap_node: the ROS 1 front end of bag fusion. Its private parameters use
// robot_localization's names (fusion/rl_params.hpp, docs/ros_node.md); launch/ has examples.
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <csignal>

#include "core/error.hpp"
#include "ros/fusion_node.hpp"
#include "ros/param_tree.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;

void request_stop(int) { g_stop = 1; }

}  // namespace

int main(int argc, char** argv) {
  // Our own SIGINT handler: the report below must be logged before roscpp shuts down (it logs
  // nothing after).
  ros::init(argc, argv, "fusionmap_node", ros::init_options::NoSigintHandler);
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  ros::NodeHandle nh;
  const std::string name = ros::this_node::getName();
  XmlRpc::XmlRpcValue params;
  if (!ros::param::get(name, params) || params.getType() != XmlRpc::XmlRpcValue::TypeStruct) {
    ROS_FATAL("fusionmap_node: no parameters under %s: load a parameter file into the node's namespace (see "
              "launch/test2.launch and docs/ros_node.md)", name.c_str());
    return 1;
  }
  try {
    fusionmap::rosnode::FusionNode node(nh, fusionmap::rosnode::to_yaml(params, name), name + " (private parameters)",
                                        name);
    while (ros::ok() && !g_stop) ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.05));
    node.report();
  } catch (const fusionmap::Error& e) {
    ROS_FATAL("fusionmap_node: %s", e.what());
    ros::shutdown();
    return 1;
  }
  ros::shutdown();
  return 0;
}
