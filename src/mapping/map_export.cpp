#include "mapping/map_export.hpp"

#include <fmt/format.h>

#include <memory>

#include "core/error.hpp"
#include "mapping/mapper.hpp"

namespace fusionmap::mapping {

namespace {

/// The map's stored camera; an Error for a map made before it was kept.
MapCamera stored_camera(const MapDatabase& db) {
  const std::optional<MapCamera> camera = db.camera();
  if (!camera) {
    throw Error(fmt::format("{}: the map stores no camera (it was made before the camera was kept); map its images "
                            "again with `fusionmap map`",
                            db.path()));
  }
  return *camera;
}

/// The stored nodes' images as a sequence's frames (RgbdEntry::index: the node's position).
class StoredFrames final : public FrameProvider {
 public:
  StoredFrames(const MapDatabase& db, std::vector<int> ids, double depth_scale)
      : db_(db), ids_(std::move(ids)), depth_scale_(depth_scale) {}
  void ensure(const RgbdEntry&) const override {}
  bool provide(const RgbdEntry& e, cv::Mat& bgr, cv::Mat& depth_raw) const override {
    const StoredNode n = db_.load_node(ids_.at(static_cast<std::size_t>(e.index)));
    bgr = n.frame.rgb;
    n.frame.depth.convertTo(depth_raw, CV_16U, depth_scale_);
    return true;
  }

 private:
  const MapDatabase& db_;
  std::vector<int> ids_;
  double depth_scale_;
};

}  // namespace

MapRun reprocess_map(const MapDatabase& src, const MapperOptions& opt, MapDatabase& out,
                     const std::function<void(int, int)>& progress) {
  if (src.path() == out.path()) throw Error(fmt::format("{}: a map is reprocessed into another database", src.path()));
  const MapCamera camera = stored_camera(src);
  const std::vector<StoredNode> stored = src.nodes(false);
  if (stored.size() < 2) throw Error(fmt::format("{}: a map of fewer than 2 nodes has nothing to reprocess", src.path()));
  if (const std::optional<std::string> starts = src.meta("session_starts"); starts && starts->find(' ') != std::string::npos) {
    throw Error(fmt::format("{}: a map of several sessions (first nodes {}) cannot be reprocessed yet: each session's "
                            "stamps restart",
                            src.path(), *starts));
  }
  RgbdSequence seq;
  seq.intrinsics = camera.K;
  seq.depth_scale = camera.K.depth_scale;
  std::vector<int> ids;
  Trajectory poses;
  for (const StoredNode& n : stored) ids.push_back(n.id);
  auto frames = std::make_shared<const StoredFrames>(src, ids, seq.depth_scale);
  for (std::size_t i = 0; i < stored.size(); ++i) {
    RgbdEntry e;
    e.t = e.t_depth = stored[i].t;
    e.rgb_path = fmt::format("{}#node{}/rgb", src.path(), stored[i].id);
    e.depth_path = fmt::format("{}#node{}/depth", src.path(), stored[i].id);
    e.provider = frames;
    e.index = static_cast<int>(i);
    seq.frames.push_back(e);
    StampedPose p;
    p.t = stored[i].t;
    p.p = stored[i].T_map_base.translation();
    p.q = Eigen::Quaterniond(stored[i].T_map_base.linear()).normalized();
    poses.push_back(p);
  }
  OdometrySource odom(poses, src.path() + " (its nodes' odometry)");
  std::vector<StampedCovariance> cov;
  for (const NodeCovariance& c : src.odometry_covariances()) {
    StampedCovariance sc;
    sc.t = stored.at(static_cast<std::size_t>(c.node_id - 1)).t;
    sc.cov = c.cov;
    sc.has_relative = c.relative.has_value();
    if (c.relative) sc.rel_cov = *c.relative;
    cov.push_back(sc);
  }
  if (!cov.empty()) odom.set_covariances(std::move(cov));
  Calibration calib;
  calib.T_base_camera = camera.T_base_camera;
  MapperOptions o = opt;
  if (o.nodes.detection_rate_hz <= 0) o.nodes.detection_rate_hz = 1e6;  // Every stored node is a candidate.
  return run_mapper(seq, calib, odom, o, progress, &out);
}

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
  const std::optional<MapCamera> camera = stored_camera(db);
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
