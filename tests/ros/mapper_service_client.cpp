// Calls fusionmap_mapper_node's services as a user's tool would (std_srvs):
//   mapper_service_client save SERVICE          (std_srvs/Trigger)
//   mapper_service_client pause SERVICE on|off  (std_srvs/SetBool)
// Prints the node's answer; exit 0 when it succeeded.
#include <ros/ros.h>
#include <std_srvs/SetBool.h>
#include <std_srvs/Trigger.h>

#include <cstdio>
#include <string>

template <class Srv>
int call(ros::NodeHandle& nh, const std::string& name, Srv& srv) {
  ros::ServiceClient c = nh.serviceClient<Srv>(name);
  if (!c.waitForExistence(ros::Duration(10.0))) {
    std::fprintf(stderr, "mapper_service_client: no service %s\n", name.c_str());
    return 1;
  }
  if (!c.call(srv)) {
    std::fprintf(stderr, "mapper_service_client: the call to %s failed\n", name.c_str());
    return 1;
  }
  std::printf("%s: %s\n", name.c_str(), srv.response.message.c_str());
  return srv.response.success ? 0 : 1;
}

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "";
  if (!((what == "save" && argc == 3) || (what == "pause" && argc == 4))) {
    std::fprintf(stderr, "usage: mapper_service_client save SERVICE | pause SERVICE on|off\n");
    return 2;
  }
  ros::init(argc, argv, "mapper_service_client", ros::init_options::AnonymousName);
  ros::NodeHandle nh;
  if (what == "save") {
    std_srvs::Trigger srv;
    return call(nh, argv[2], srv);
  }
  std_srvs::SetBool srv;
  srv.request.data = std::string(argv[3]) == "on";
  return call(nh, argv[2], srv);
}
