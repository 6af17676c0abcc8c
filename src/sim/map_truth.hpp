#pragma once
// How a map's cloud compares with the simulated room: the measures of the mapper's density
// experiment (the paper's Fig. 4, with the accuracy the paper lacks).
//  - accuracy: each point's distance to the nearest true surface;
//  - covered surface: the distinct 1 cm cells of the true surfaces that have a map point within
//    1 cm, so that re-observed surface counts once, however many points it got;
//  - walls: a line fitted to each wall's points (its offset and tilt), the "walls within 2 cm of
//    the true planes" check.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/scene.hpp"
#include "sim/world.hpp"

namespace fusionmap {

struct CloudAccuracy {
  long points = 0;
  double mean_m = 0.0, median_m = 0.0, p95_m = 0.0;  ///< Distance to the nearest true surface.
};
CloudAccuracy cloud_accuracy(const Scene& scene, const std::vector<Eigen::Vector3d>& points);

/// The ids (face and cell indices packed in 64 bits) of the cell_m x cell_m cells of the scene's
/// faces with a point within tol_m of them: sorted, each once.
std::vector<std::uint64_t> surface_cell_ids(const Scene& scene, const std::vector<Eigen::Vector3d>& points,
                                            double cell_m, double tol_m);
/// How many distinct cells surface_cell_ids finds.
long covered_surface_cells(const Scene& scene, const std::vector<Eigen::Vector3d>& points, double cell_m = 0.01,
                           double tol_m = 0.01);

struct WallFit {
  std::string name;          ///< "x=0", "x=max", "y=0", "y=max".
  long points = 0;           ///< Points whose nearest surface is this wall, within band_m, on the fit.
  double offset_m = 0.0;     ///< Fitted signed distance into the room at the middle of the points' extent.
  double tilt_rad = 0.0;     ///< Fitted angle of the wall against the true one.
  double worst_m = 0.0;      ///< Largest |fitted distance| over the points' extent (5th-95th percentile).
  double from_m = 0.0, to_m = 0.0;  ///< That extent, along the wall.
};
/// A least-squares line, signed distance against position along the wall, through the points of
/// each of the room's four walls: those between 0.3 m and 0.3 m below the ceiling, within band_m
/// of the wall, and nearer this wall than any other surface. Walls with fewer than min_points
/// are left out.
std::vector<WallFit> fit_room_walls(const Scene& scene, const WorldOptions& world,
                                    const std::vector<Eigen::Vector3d>& points, double band_m = 0.15,
                                    long min_points = 200);

}  // namespace fusionmap
