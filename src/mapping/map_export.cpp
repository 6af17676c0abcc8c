#include "mapping/map_export.hpp"

#include <fmt/format.h>

#include "core/error.hpp"
#include "mapping/mapper.hpp"

namespace fusionmap::mapping {

MapperOptions stored_options(const MapDatabase& db, std::string& note) {
  const std::optional<std::string> text = db.meta("mapper_options");
  if (!text) {
    note = "the map stores no mapper options (made before they were kept): the defaults apply";
    return MapperOptions{};
  }
  note = "the mapper options the map was made with";
  return mapper_options_from_yaml(*text, db.path() + " (mapper_options)");
}

MapExport export_map(const MapDatabase& db, const MapperOptions& opt) {
  const std::optional<MapCamera> camera = db.camera();
  if (!camera) {
    throw Error(fmt::format("{}: the map stores no camera (it was made before the camera was kept); map its images "
                            "again with `fusionmap map` to export it",
                            db.path()));
  }
  const std::vector<StoredNode> stored = db.nodes(false);
  if (stored.empty()) throw Error(fmt::format("{}: the map has no node", db.path()));
  const std::vector<std::optional<Pose2>> optimized = db.optimized();
  MapExport out;
  out.nodes = static_cast<int>(stored.size());
  NodeList nodes;
  std::vector<Eigen::Isometry3d> poses;
  std::vector<LocalGrid> grids;
  for (std::size_t i = 0; i < stored.size(); ++i) {
    const StoredNode& s = stored[i];
    MapNode n;
    n.id = s.id;
    n.t = s.t;
    n.T_map_base = s.T_map_base;
    n.in_working_memory = false;  // assemble_cloud rebuilds its cloud from the database.
    const bool opt_pose = i < optimized.size() && optimized[i];
    out.optimized += opt_pose;
    poses.push_back(opt_pose ? with_planar_pose(s.T_map_base, *optimized[i]) : s.T_map_base);
    if (s.has_grid) {
      grids.push_back(s.grid);
    } else {
      const StoredNode full = db.load_node(s.id);
      const Cloud c = node_cloud(full.frame.rgb, full.frame.depth, camera->K, camera->T_base_camera, opt.cloud);
      grids.push_back(make_local_grid(c, camera->T_base_camera.translation(), opt.grid));
      ++out.grids_rebuilt;
    }
    StampedPose p;
    p.t = s.t;
    p.p = poses.back().translation();
    p.q = Eigen::Quaterniond(poses.back().linear()).normalized();
    out.trajectory.push_back(p);
    nodes.push_back(std::move(n));
  }
  out.cloud = assemble_cloud(nodes, poses, opt.cloud, db, camera->K, camera->T_base_camera);
  out.grid = assemble_grid(grids, poses, opt.grid);
  return out;
}

}  // namespace fusionmap::mapping
