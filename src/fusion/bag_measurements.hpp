#pragma once
// Measurements from a bag's messages, one builder per message type, each taking its messages into
// base_link with the source's mounting (fusion/extrinsics.hpp). Used by fuse_bag.
#include <vector>

#include "fusion/bag_fusion.hpp"
#include "fusion/measurement.hpp"

namespace fusionmap::fusion {

/// What every builder needs: the bag, the config, the static transforms, and where to put its
/// results.
struct BagInput {
  const Bag& bag;
  const BagFusionConfig& cfg;
  const StaticTransforms& tf;
  BagFusionRun& run;
  std::vector<Measurement>& out;
};

void add_odometry(BagInput& in, const BagSource& src, int sensor);
void add_imu(BagInput& in, const BagSource& src, int sensor);
void add_pose(BagInput& in, const BagSource& src, int sensor);
void add_twist(BagInput& in, const BagSource& src, int sensor);
void add_hedge(BagInput& in, const BagSource& src, int sensor);
void add_range(BagInput& in, const BagSource& src, int sensor);

}  // namespace fusionmap::fusion
