// rtabmap-params: the detection rate follows the odometry's rate, short-term memory is sized in
// seconds (50 nodes at 10 Hz, 5 at 1 Hz for the default 5 s), the node thresholds come from the
// mapper options, and a rate of 0 is an error that says what to pass.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "mapping/rtabmap_params.hpp"

namespace fusionmap::mapping {

TEST(RtabmapParams, FollowTheFusedRate) {
  RtabmapParamsInput in;
  in.odom_rate_hz = 10.0;
  in.rate_source = "test";
  std::string y = rtabmap_params_yaml(in);
  EXPECT_NE(y.find("Rtabmap/DetectionRate: \"10\"\n"), std::string::npos) << y;
  EXPECT_NE(y.find("Mem/STMSize: \"50\"\n"), std::string::npos) << y;
  EXPECT_NE(y.find("RGBD/LinearUpdate: \"0.1\"\n"), std::string::npos) << y;
  EXPECT_NE(y.find("odom_frame_id: \"\"\n"), std::string::npos) << y;
  in.odom_rate_hz = 1.0;
  in.mapper.nodes.linear_update_m = 0.25;
  in.mapper.graph.stm_seconds = 5.0;
  y = rtabmap_params_yaml(in);
  EXPECT_NE(y.find("Rtabmap/DetectionRate: \"1\"\n"), std::string::npos) << y;
  EXPECT_NE(y.find("Mem/STMSize: \"5\"\n"), std::string::npos) << y;
  EXPECT_NE(y.find("RGBD/LinearUpdate: \"0.25\"\n"), std::string::npos) << y;
  in.odom_rate_hz = 0.1;
  in.mapper.graph.stm_seconds = 1.0;
  EXPECT_EQ(stm_size(in), 1);  // At least one node.
  in.odom_rate_hz = 0.0;
  EXPECT_THROW(rtabmap_params_yaml(in), Error);
}

}  // namespace fusionmap::mapping
