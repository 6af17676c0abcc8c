#pragma once
// A map database on its own, into the products `fusionmap map` writes (and mapped again with other
// options, `fusionmap map-reprocess`): the cloud (rebuilt from the
// stored images with the stored camera, at the optimised poses, filtered as asked), the occupancy
// grid (from the stored local grids) and the trajectory. The database holds all it needs: the
// camera (intrinsics and mounting) and the options of the session that made it.
#include <functional>
#include <string>
#include <vector>

#include "io/trajectory.hpp"
#include "mapping/map_database.hpp"
#include "mapping/mapper.hpp"
#include "mapping/mapper_options.hpp"
#include "mapping/occupancy_grid.hpp"
#include "mapping/point_cloud.hpp"

namespace fusionmap::mapping {

struct MapExport {
  Cloud cloud;
  GlobalGrid grid;
  Trajectory trajectory;  ///< The poses used: optimised where the map was, else the odometry's.
  int nodes = 0;
  int optimized = 0;      ///< Nodes with an optimised pose.
  int grids_rebuilt = 0;  ///< Nodes without a stored local grid (an older map): rebuilt from their images.
};

/// The map's nodes mapped again with other options into `out` (another database, empty or to be
/// continued): each stored node is a frame, with its stored images, odometry pose and covariances,
/// and the stored camera. Detection, link search and the optimisation run afresh; the images are
/// the stored ones (the colour as its JPEG decodes). Throws Error as export_map does, or when `out`
/// is the same file.
MapRun reprocess_map(const MapDatabase& src, const MapperOptions& opt, MapDatabase& out,
                     const std::function<void(int, int)>& progress = {});

/// The options the map was made with (its stored mapper_options), or the defaults when it has
/// none; `note` says which.
MapperOptions stored_options(const MapDatabase& db, std::string& note);

/// Throws Error naming the database when it has no stored camera (a map made before it was kept)
/// or no node. `opt`'s cloud and grid options decide the products.
MapExport export_map(const MapDatabase& db, const MapperOptions& opt);

}  // namespace fusionmap::mapping
