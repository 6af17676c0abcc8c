#include "mapping/mapper.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "mapping/loop_closure.hpp"

namespace fusionmap::mapping {

int MapRun::links_of(LinkType t) const {
  int n = 0;
  for (std::size_t k = 0; k < links.size(); ++k) {
    const bool rejected = std::find(graph.rejected.begin(), graph.rejected.end(), static_cast<int>(k)) != graph.rejected.end();
    n += links[k].type == t && !rejected;
  }
  return n;
}

Eigen::Isometry3d MapRun::optimized_pose(std::size_t i) const {
  const Eigen::Isometry3d& T = nodes[i].T_map_base;
  if (i >= graph.poses.size()) return T;
  const Pose2 o = planar(T), g = graph.poses[i];
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::AngleAxisd(g.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                 Eigen::AngleAxisd(-o.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * T.linear();
  out.translation() = Eigen::Vector3d(g.x, g.y, T.translation().z());
  return out;
}

namespace {
Link odometry_link(const MapNode& a, const MapNode& b, int ia, const GraphLinkOptions& g) {
  const Pose2 d = between(planar(a.T_map_base), planar(b.T_map_base));
  const double st = g.odometry_sigma_floor_m + g.odometry_sigma_per_m * std::hypot(d.x, d.y);
  const double sr = g.odometry_sigma_floor_rad + g.odometry_sigma_per_rad * std::abs(d.yaw);
  return {ia, ia + 1, LinkType::kOdometry, d, Eigen::Vector3d(1 / (st * st), 1 / (st * st), 1 / (sr * sr)).asDiagonal()};
}

/// Verifies the newest node against its proximity candidates; adds the links that pass.
void link_by_proximity(MapRun& run, const CameraIntrinsics& K, const Eigen::Isometry3d& T_base_camera,
                       const VoOptions& vo, const GraphLinkOptions& g) {
  if (g.proximity_radius_m <= 0) return;
  std::vector<Pose2> poses;
  std::vector<double> t;
  for (const MapNode& n : run.nodes) {
    poses.push_back(planar(n.T_map_base));
    t.push_back(n.t);
  }
  const int i = static_cast<int>(run.nodes.size()) - 1;
  const Eigen::Matrix3d info =
      Eigen::Vector3d(1 / (g.loop_sigma_m * g.loop_sigma_m), 1 / (g.loop_sigma_m * g.loop_sigma_m),
                      1 / (g.loop_sigma_rad * g.loop_sigma_rad)).asDiagonal();
  for (int j : proximity_candidates(poses, t, i, g)) {
    ++run.proximity_tried;
    const Verification v = verify_link(run.nodes[j].features, run.nodes[i].features, K, T_base_camera, vo, g.min_inliers);
    if (v.ok) run.links.push_back({j, i, LinkType::kProximity, v.measured, info});
  }
}
}  // namespace

long MapRun::raw_points() const {
  long n = 0;
  for (const MapNode& node : nodes) n += static_cast<long>(node.cloud_in_base.size());
  return n;
}

namespace {
/// A node from a decoded frame: its cloud, local grid and features.
MapNode make_node(int id, double t, const Eigen::Isometry3d& T, const RgbdFrame& f, const CameraIntrinsics& K,
                  const Calibration& calib, const MapperOptions& opt, const FeatureExtractor& extractor) {
  MapNode node;
  node.id = id;
  node.t = t;
  node.T_map_base = T;
  node.cloud_in_base = node_cloud(f.rgb, f.depth, K, calib.T_base_camera, opt.cloud);
  node.grid = make_local_grid(node.cloud_in_base, calib.T_base_camera.translation(), opt.grid);
  cv::Mat grey;
  cv::cvtColor(f.rgb, grey, cv::COLOR_BGR2GRAY);
  node.features = extractor.extract(grey, f.depth);
  return node;
}

/// Why a loaded frame cannot make a node (empty: it can).
std::string frame_problem(const RgbdEntry& e, const RgbdFrame& f, const FrameLoad& load, const CameraIntrinsics& K) {
  if (!load.ok) return load.reason;
  if (f.rgb.size() != f.depth.size() || f.rgb.cols != K.width || f.rgb.rows != K.height) {
    return fmt::format("{}: {}x{} but the intrinsics are for {}x{}", e.rgb_path, f.rgb.cols, f.rgb.rows, K.width, K.height);
  }
  return {};
}
}  // namespace

MapRun run_mapper(const RgbdSequence& seq, const Calibration& calib, const OdometrySource& odom,
                  const MapperOptions& opt, const std::function<void(int, int)>& progress, MapDatabase* db) {
  MapRun run;
  run.frames = static_cast<int>(seq.frames.size());
  run.rate_is_auto = opt.nodes.detection_rate_hz <= 0;
  run.detection_rate_hz = run.rate_is_auto ? odom.measured_rate_hz() : opt.nodes.detection_rate_hz;
  NodeSelector selector(run.detection_rate_hz, opt.nodes);
  const VoOptions vo;  // The VO's feature and PnP settings.
  const FeatureExtractor extractor(seq.intrinsics, vo);
  if (db) {
    for (const StoredNode& n : db->nodes(true)) {
      run.nodes.push_back(make_node(n.id, n.t, n.T_map_base, n.frame, seq.intrinsics, calib, opt, extractor));
      selector.made_node(n.t, n.T_map_base);
    }
    run.links = db->links();
    run.resumed_nodes = static_cast<int>(run.nodes.size());
  }
  const double t_resume = run.nodes.empty() ? -1e300 : run.nodes.back().t;
  for (int k = 0; k < run.frames; ++k) {
    const RgbdEntry& e = seq.frames[k];
    if (progress && (k % 100 == 0 || k + 1 == run.frames)) progress(k + 1, run.frames);
    if (e.t <= t_resume) continue;
    const std::optional<Eigen::Isometry3d> T = odom.pose_at(e.t, opt.nodes.max_pose_gap_s);
    if (!T) {
      if (run.no_pose++ == 0) run.first_no_pose_t = e.t;
      continue;
    }
    if (odom.has_covariance() && opt.nodes.max_heading_std_rad > 0 &&
        std::sqrt(odom.covariance_at(e.t)(2, 2)) > opt.nodes.max_heading_std_rad) {
      ++run.heading_unknown;
      continue;
    }
    const FrameDecision d = selector.decide(e.t, *T);
    if (d == FrameDecision::kTooSoon) {
      ++run.too_soon;
      continue;
    }
    selector.looked_at(e.t);
    if (d == FrameDecision::kNotMoved) {
      ++run.not_moved;
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    RgbdFrame f;
    const FrameLoad load = load_frame(e, seq.depth_scale, f);
    const std::string problem = frame_problem(e, f, load, seq.intrinsics);
    if (!problem.empty()) {
      ++run.bad_frames;
      if (run.bad_frame_reasons.size() < 20) run.bad_frame_reasons.push_back(problem);
      continue;
    }
    const int id = static_cast<int>(run.nodes.size()) + 1;
    run.nodes.push_back(make_node(id, e.t, *T, f, seq.intrinsics, calib, opt, extractor));
    selector.made_node(e.t, *T);
    const std::size_t first_new_link = run.links.size();
    if (id > 1) run.links.push_back(odometry_link(run.nodes[id - 2], run.nodes[id - 1], id - 2, opt.graph));
    link_by_proximity(run, seq.intrinsics, calib.T_base_camera, vo, opt.graph);
    if (db) {
      db->add_node(id, e.t, *T, f, 1000.0,
                   std::vector<Link>(run.links.begin() + static_cast<std::ptrdiff_t>(first_new_link), run.links.end()));
    }
    run.update_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Pose2> initial;
  for (const MapNode& node : run.nodes) initial.push_back(planar(node.T_map_base));
  GraphOptions go;
  go.max_error_sigmas = opt.graph.max_error_sigmas;
  std::vector<Prior> priors;
  if (odom.has_covariance() && opt.graph.absolute_priors) {
    for (std::size_t i = 0; i < run.nodes.size(); ++i) {
      const Eigen::Matrix3d cov = odom.covariance_at(run.nodes[i].t) + 1e-10 * Eigen::Matrix3d::Identity();
      priors.push_back({static_cast<int>(i), initial[i], cov.inverse()});
    }
  }
  run.priors = static_cast<int>(priors.size());
  run.graph = initial.empty() ? GraphResult{} : optimize_graph(initial, run.links, go, priors);
  run.optimize_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (db && !run.graph.poses.empty()) db->set_optimized(run.graph.poses);
  return run;
}

Cloud assemble_cloud(const std::vector<MapNode>& nodes, const std::vector<Eigen::Isometry3d>& poses,
                     const CloudOptions& opt) {
  Cloud all;
  for (std::size_t i = 0; i < nodes.size() && i < poses.size(); ++i) append_transformed(nodes[i].cloud_in_base, poses[i], all);
  return voxel_filter(all, opt.voxel_size_m);
}

std::vector<Eigen::Isometry3d> optimized_poses(const MapRun& run) {
  std::vector<Eigen::Isometry3d> out;
  for (std::size_t i = 0; i < run.nodes.size(); ++i) out.push_back(run.optimized_pose(i));
  return out;
}

std::vector<Eigen::Isometry3d> node_poses(const std::vector<MapNode>& nodes) {
  std::vector<Eigen::Isometry3d> out;
  out.reserve(nodes.size());
  for (const MapNode& n : nodes) out.push_back(n.T_map_base);
  return out;
}

}  // namespace fusionmap::mapping
