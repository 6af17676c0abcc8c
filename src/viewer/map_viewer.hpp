#pragma once
// An interactive 3D view of maps in one self-contained HTML file: each map's coloured cloud, its
// trajectories and its 2D occupancy grid (on the floor), with orbit controls. three.js comes from
// Debian's libjs-three (r111: build/three.min.js and examples/js/controls/OrbitControls.js) and
// is inlined, so the page opens offline from the one file. `fusionmap view` writes it for a map
// directory; the paper experiment's report embeds it.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "io/trajectory.hpp"
#include "mapping/occupancy_grid.hpp"
#include "mapping/point_cloud.hpp"

namespace fusionmap::viewer {

struct ViewTrajectory {
  std::string name;
  std::string colour = "#cc3333";  ///< CSS colour.
  Trajectory poses;
};

struct ViewGrid {
  double cell_size_m = 0.05;
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();  ///< Map position of the lower-left corner.
  int width = 0, height = 0;
  std::vector<uint8_t> pgm;  ///< map_server values, row-major from the top row: 0 occupied, 254 free, 205 unknown.
};

struct MapView {
  std::string name;
  std::vector<Eigen::Vector3f> points;
  std::vector<uint8_t> rgb;  ///< 3 per point.
  std::vector<ViewTrajectory> trajectories;
  ViewGrid grid;             ///< width 0: none.
};

/// A map directory of `fusionmap map` (cloud.ply, optimized.tum, grid.pgm + grid.yaml), the cloud
/// decimated evenly to at most max_points. Missing grid or trajectory files are left out; a
/// missing or unreadable cloud.ply is an Error naming it.
MapView load_map_dir(const std::string& dir, std::size_t max_points, const std::string& name = "map");

/// A view of a map in memory (what the experiment's report shows).
MapView from_map(const std::string& name, const mapping::Cloud& cloud, std::vector<ViewTrajectory> trajectories,
                 const mapping::GlobalGrid* grid, std::size_t max_points);

/// Keeps every k-th point so that at most max_points are left.
void decimate(MapView& v, std::size_t max_points);

/// The page: a selector when there are several views. `three_dir` is libjs-three's directory; an
/// Error says when its scripts are missing (scripts/setup.sh installs libjs-three).
std::string viewer_html(const std::vector<MapView>& views, const std::string& title,
                        const std::string& three_dir = "/usr/share/javascript/three");

/// The viewer as an element to put inside another page (the experiment report): the scripts and
/// a canvas per view.
std::string viewer_fragment(const std::vector<MapView>& views, const std::string& three_dir = "/usr/share/javascript/three");

}  // namespace fusionmap::viewer
