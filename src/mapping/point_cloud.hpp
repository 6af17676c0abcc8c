#pragma once
// Coloured point clouds: a node's cloud back-projected from its depth image, clouds moved into
// the map frame, a voxel filter, and nearest-neighbour queries on a voxel hash.
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <unordered_map>
#include <vector>

#include "io/calibration.hpp"
#include "mapping/mapper_options.hpp"

namespace fusionmap::mapping {

struct ColouredPoint {
  Eigen::Vector3f p;   ///< Position, m (frame given by the cloud's owner).
  uint8_t r = 0, g = 0, b = 0;
};

using Cloud = std::vector<ColouredPoint>;

/// Back-projects every `decimation`-th pixel with depth in [min, max] (depth CV_32FC1 in metres,
/// colour CV_8UC3 BGR), into base_link through T_base_camera.
Cloud node_cloud(const cv::Mat& bgr, const cv::Mat& depth_m, const CameraIntrinsics& K,
                 const Eigen::Isometry3d& T_base_camera, const CloudOptions& opt);

/// Appends `cloud` moved by T to `out`.
void append_transformed(const Cloud& cloud, const Eigen::Isometry3d& T, Cloud& out);

/// One point per occupied voxel of edge `size` (the centroid, with the mean colour); size 0
/// returns the cloud as is. The output order is deterministic (by first point of each voxel).
Cloud voxel_filter(const Cloud& cloud, double size);

/// Nearest-neighbour search within a radius, on a hash of cells of that radius.
class NeighbourIndex {
 public:
  NeighbourIndex(const Cloud& cloud, double radius);
  /// Distance to the nearest point within the radius; negative when there is none.
  double nearest(const Eigen::Vector3f& q) const;

 private:
  static uint64_t key(int x, int y, int z);
  const Cloud& cloud_;
  double radius_;
  std::unordered_map<uint64_t, std::vector<uint32_t>> cells_;
};

}  // namespace fusionmap::mapping
