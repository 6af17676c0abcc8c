#pragma once
// The simulated room: a box with the IPS beacons high on its walls, furniture and textured
// surfaces (for the RGB-D renderer of the camera step). The map frame's origin is the room's floor
// corner, x along the longer wall, z up.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "io/calibration.hpp"

namespace fusionmap {

/// A surface pattern for the renderer: a seeded procedural texture, or none (a bare surface,
/// where visual odometry finds few features, as on real painted walls).
struct Texture {
  std::string kind = "noise";  ///< "noise" (multi-scale value noise), "checker", "stripes" or "plain".
  uint64_t seed = 1;           ///< Seed of the pattern (repeatable).
  double scale_m = 0.25;       ///< Size of the pattern's largest feature, m.
  Eigen::Vector3d rgb{0.6, 0.6, 0.6};  ///< Base colour, 0..1.
};

/// A piece of furniture: an axis-aligned box (in its own frame) standing on the floor.
struct Furniture {
  std::string name;
  Eigen::Vector2d center_xy_m = Eigen::Vector2d::Zero();  ///< Centre of the footprint in map, m.
  double yaw_rad = 0.0;                                   ///< Rotation about z.
  Eigen::Vector3d size_m{0.5, 0.5, 0.5};                  ///< Extent along its x, y, z, m.
  Texture texture;
};

struct WorldOptions {
  Eigen::Vector3d room_size_m{6.0, 5.0, 2.8};  ///< Room extent along x, y, z, m.
  /// Textures of the four walls (x = 0, y = 0, x = max, y = max), the floor and the ceiling.
  /// Two walls are plain on purpose: bare walls are where visual odometry struggles.
  std::vector<Texture> wall_textures{{"noise", 11, 0.3, {0.75, 0.72, 0.65}},
                                     {"plain", 12, 0.3, {0.85, 0.85, 0.82}},
                                     {"stripes", 13, 0.4, {0.55, 0.62, 0.70}},
                                     {"plain", 14, 0.3, {0.80, 0.80, 0.78}}};
  Texture floor_texture{"checker", 21, 0.4, {0.45, 0.38, 0.30}};
  Texture ceiling_texture{"plain", 22, 1.0, {0.95, 0.95, 0.95}};
  /// Furniture along the walls, clear of the paper's driving paths.
  std::vector<Furniture> furniture{
      {"table", {5.0, 4.72}, 0.0, {1.2, 0.5, 0.75}, {"noise", 31, 0.15, {0.55, 0.35, 0.20}}},
      {"shelf", {0.3, 4.15}, 0.0, {0.4, 1.2, 1.9}, {"stripes", 32, 0.2, {0.30, 0.30, 0.35}}},
      {"sofa", {3.0, 4.75}, 0.0, {1.8, 0.45, 0.8}, {"noise", 33, 0.1, {0.20, 0.35, 0.55}}},
      {"cabinet", {5.75, 4.5}, 0.0, {0.5, 0.9, 1.1}, {"checker", 34, 0.12, {0.70, 0.70, 0.65}}},
      {"box", {2.2, 0.25}, 0.4, {0.4, 0.3, 0.45}, {"noise", 35, 0.05, {0.80, 0.60, 0.30}}}};  /// The stationary beacons, high on the walls near the corners (heights differ a little, as
  /// they do when fitted by hand).
  std::vector<Beacon> beacons{{1, {0.05, 0.10, 2.50}},
                              {2, {5.95, 0.20, 2.45}},
                              {3, {5.90, 4.95, 2.55}},
                              {4, {0.10, 4.90, 2.40}}};
};

}  // namespace fusionmap
