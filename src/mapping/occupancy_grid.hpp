#pragma once
// 2D occupancy: each node keeps a local grid from its own depth (RTAB-Map's Grid/ idea): the
// cells of its obstacle points (between ground_max_height and obstacle_max_height above the
// floor) and of its ground points, in the node's base_link frame, and where the camera was. The
// global grid is assembled from the nodes at their (optimised) poses: each ray from the camera
// to a cell marks the cells it crosses free (log-odds miss) and its end occupied (hit) or, for
// ground, free. Written as ROS map_server's PGM + YAML.
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "mapping/mapper_options.hpp"
#include "mapping/point_cloud.hpp"

namespace fusionmap::mapping {

struct LocalGrid {
  std::vector<Eigen::Vector2f> obstacles;  ///< Cell centres in base_link, m (one per cell).
  std::vector<Eigen::Vector2f> ground;     ///< Cell centres in base_link, m.
  Eigen::Vector2f sensor = Eigen::Vector2f::Zero();  ///< The camera's position in base_link, m.
};

/// From a node's cloud in base_link (z up from the floor).
LocalGrid make_local_grid(const Cloud& cloud_in_base, const Eigen::Vector3d& p_camera_in_base, const GridOptions& opt);

struct GlobalGrid {
  double cell_size_m = 0.05;
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();  ///< Map position of cell (0, 0)'s lower-left corner.
  int width = 0, height = 0;
  std::vector<float> log_odds;  ///< Row-major from the bottom row (y = origin), 0 = unknown.
  int occupied() const;         ///< Cells with occupancy probability above 0.65.
  int free() const;             ///< Cells below 0.196.
  float at(int ix, int iy) const { return log_odds[static_cast<std::size_t>(iy) * width + ix]; }
};

/// Assembles the local grids at their poses (T_map_base per node).
GlobalGrid assemble_grid(const std::vector<LocalGrid>& locals, const std::vector<Eigen::Isometry3d>& poses,
                         const GridOptions& opt);

/// The grid as map_server's image values, row-major from the top row (largest y): occupied 0,
/// free 254, unknown 205.
std::vector<uint8_t> map_server_values(const GlobalGrid& grid);

/// Writes `<stem>.pgm` and `<stem>.yaml` (map_server: image, resolution, origin, negate,
/// occupied_thresh, free_thresh); occupied 0, free 254, unknown 205.
void write_grid(const std::string& stem_path, const GlobalGrid& grid);

}  // namespace fusionmap::mapping
