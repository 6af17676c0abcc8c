#include "mapping/point_cloud.hpp"

#include <cmath>

namespace fusionmap::mapping {

Cloud node_cloud(const cv::Mat& bgr, const cv::Mat& depth_m, const CameraIntrinsics& K,
                 const Eigen::Isometry3d& T_base_camera, const CloudOptions& opt) {
  Cloud out;
  const Eigen::Isometry3f T = T_base_camera.cast<float>();
  const int step = opt.decimation;
  out.reserve(static_cast<std::size_t>(depth_m.rows / step + 1) * (depth_m.cols / step + 1));
  for (int v = 0; v < depth_m.rows; v += step) {
    const auto* z = depth_m.ptr<float>(v);
    const auto* c = bgr.ptr<cv::Vec3b>(v);
    for (int u = 0; u < depth_m.cols; u += step) {
      const float d = z[u];
      if (!(d >= opt.min_depth_m && d <= opt.max_depth_m)) continue;
      const Eigen::Vector3f p_camera(static_cast<float>((u - K.cx) / K.fx) * d, static_cast<float>((v - K.cy) / K.fy) * d, d);
      out.push_back({T * p_camera, c[u][2], c[u][1], c[u][0]});
    }
  }
  return out;
}

void append_transformed(const Cloud& cloud, const Eigen::Isometry3d& T, Cloud& out) {
  const Eigen::Isometry3f Tf = T.cast<float>();
  out.reserve(out.size() + cloud.size());
  for (const ColouredPoint& q : cloud) out.push_back({Tf * q.p, q.r, q.g, q.b});
}

namespace {
struct VoxelSum {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  double r = 0, g = 0, b = 0;
  int n = 0;
};

uint64_t pack(int x, int y, int z) {
  // 21 bits per axis, offset so negative indices pack too: +-1e6 cells.
  auto u = [](int v) { return static_cast<uint64_t>(static_cast<int64_t>(v) + (1 << 20)) & 0x1fffff; };
  return (u(x) << 42) | (u(y) << 21) | u(z);
}

Eigen::Vector3i cell_of(const Eigen::Vector3f& p, double size) {
  return {static_cast<int>(std::floor(p.x() / size)), static_cast<int>(std::floor(p.y() / size)),
          static_cast<int>(std::floor(p.z() / size))};
}
}  // namespace

Cloud voxel_filter(const Cloud& cloud, double size) {
  if (size <= 0) return cloud;
  std::unordered_map<uint64_t, std::size_t> index;
  std::vector<VoxelSum> sums;
  index.reserve(cloud.size());
  for (const ColouredPoint& q : cloud) {
    const Eigen::Vector3i c = cell_of(q.p, size);
    const auto [it, fresh] = index.try_emplace(pack(c.x(), c.y(), c.z()), sums.size());
    if (fresh) sums.emplace_back();
    VoxelSum& s = sums[it->second];
    s.p += q.p.cast<double>();
    s.r += q.r;
    s.g += q.g;
    s.b += q.b;
    ++s.n;
  }
  Cloud out;
  out.reserve(sums.size());
  for (const VoxelSum& s : sums) {
    auto mean = [&](double v) { return static_cast<uint8_t>(std::lround(v / s.n)); };
    out.push_back({(s.p / s.n).cast<float>(), mean(s.r), mean(s.g), mean(s.b)});
  }
  return out;
}

uint64_t NeighbourIndex::key(int x, int y, int z) { return pack(x, y, z); }

NeighbourIndex::NeighbourIndex(const Cloud& cloud, double radius) : cloud_(cloud), radius_(radius) {
  for (uint32_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3i c = cell_of(cloud[i].p, radius);
    cells_[key(c.x(), c.y(), c.z())].push_back(i);
  }
}

double NeighbourIndex::nearest(const Eigen::Vector3f& q) const {
  const Eigen::Vector3i c = cell_of(q, radius_);
  double best = radius_ * radius_;
  bool found = false;
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        const auto it = cells_.find(key(c.x() + dx, c.y() + dy, c.z() + dz));
        if (it == cells_.end()) continue;
        for (uint32_t i : it->second) {
          const double d2 = (cloud_[i].p - q).cast<double>().squaredNorm();
          if (d2 <= best) {
            best = d2;
            found = true;
          }
        }
      }
    }
  }
  return found ? std::sqrt(best) : -1.0;
}

}  // namespace fusionmap::mapping
