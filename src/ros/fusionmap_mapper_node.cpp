// fusionmap_mapper_node: the live RGB-D mapper beside the localization node (ros/mapper_node.hpp).
// Its private parameters: config/fusionmap_mapper_node.yaml; launch/paper_robot_mapping.launch.
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <csignal>

#include "core/error.hpp"
#include "mapping/mapper_node_params.hpp"
#include "ros/mapper_node.hpp"
#include "ros/param_tree.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;

void request_stop(int) { g_stop = 1; }

}  // namespace

int main(int argc, char** argv) {
  // Our own SIGINT handler: the last optimisation and the report come before roscpp shuts down.
  ros::init(argc, argv, "fusionmap_mapper_node", ros::init_options::NoSigintHandler);
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  ros::NodeHandle nh, private_nh("~");
  const std::string name = ros::this_node::getName();
  XmlRpc::XmlRpcValue params;
  if (!ros::param::get(name, params) || params.getType() != XmlRpc::XmlRpcValue::TypeStruct) {
    ROS_FATAL("fusionmap_mapper_node: no parameters under %s: load config/fusionmap_mapper_node.yaml into the node's "
              "namespace (see launch/paper_robot_mapping.launch)", name.c_str());
    return 1;
  }
  try {
    const fusionmap::mapping::MapperNodeParams p =
        fusionmap::mapping::read_mapper_node_params(fusionmap::rosnode::to_yaml(params, name), name + " (private parameters)");
    fusionmap::rosnode::MapperNode node(nh, private_nh, p);
    while (ros::ok() && !g_stop) ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.05));
    node.finish();
  } catch (const fusionmap::Error& e) {
    ROS_FATAL("fusionmap_mapper_node: %s", e.what());
    ros::shutdown();
    return 1;
  }
  ros::shutdown();
  return 0;
}
