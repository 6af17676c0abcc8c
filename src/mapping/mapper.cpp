#include "mapping/mapper.hpp"

#include <fmt/format.h>

#include <chrono>

namespace fusionmap::mapping {

long MapRun::raw_points() const {
  long n = 0;
  for (const MapNode& node : nodes) n += static_cast<long>(node.cloud_in_base.size());
  return n;
}

MapRun run_mapper(const RgbdSequence& seq, const Calibration& calib, const OdometrySource& odom,
                  const MapperOptions& opt, const std::function<void(int, int)>& progress) {
  MapRun run;
  run.frames = static_cast<int>(seq.frames.size());
  run.rate_is_auto = opt.nodes.detection_rate_hz <= 0;
  run.detection_rate_hz = run.rate_is_auto ? odom.measured_rate_hz() : opt.nodes.detection_rate_hz;
  NodeSelector selector(run.detection_rate_hz, opt.nodes);
  const Eigen::Vector3d p_camera_in_base = calib.T_base_camera.translation();
  for (int k = 0; k < run.frames; ++k) {
    const RgbdEntry& e = seq.frames[k];
    if (progress && (k % 100 == 0 || k + 1 == run.frames)) progress(k + 1, run.frames);
    const std::optional<Eigen::Isometry3d> T = odom.pose_at(e.t, opt.nodes.max_pose_gap_s);
    if (!T) {
      if (run.no_pose++ == 0) run.first_no_pose_t = e.t;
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
    if (load.ok && (f.rgb.size() != f.depth.size() || f.rgb.cols != seq.intrinsics.width ||
                    f.rgb.rows != seq.intrinsics.height)) {
      ++run.bad_frames;
      if (run.bad_frame_reasons.size() < 20) {
        run.bad_frame_reasons.push_back(fmt::format("{}: {}x{} but the intrinsics are for {}x{}", e.rgb_path, f.rgb.cols,
                                                    f.rgb.rows, seq.intrinsics.width, seq.intrinsics.height));
      }
      continue;
    }
    if (!load.ok) {
      ++run.bad_frames;
      if (run.bad_frame_reasons.size() < 20) run.bad_frame_reasons.push_back(load.reason);
      continue;
    }
    MapNode node;
    node.id = static_cast<int>(run.nodes.size()) + 1;
    node.t = e.t;
    node.T_map_base = *T;
    node.cloud_in_base = node_cloud(f.rgb, f.depth, seq.intrinsics, calib.T_base_camera, opt.cloud);
    node.grid = make_local_grid(node.cloud_in_base, p_camera_in_base, opt.grid);
    selector.made_node(e.t, *T);
    run.nodes.push_back(std::move(node));
    run.update_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return run;
}

Cloud assemble_cloud(const std::vector<MapNode>& nodes, const std::vector<Eigen::Isometry3d>& poses,
                     const CloudOptions& opt) {
  Cloud all;
  for (std::size_t i = 0; i < nodes.size() && i < poses.size(); ++i) append_transformed(nodes[i].cloud_in_base, poses[i], all);
  return voxel_filter(all, opt.voxel_size_m);
}

std::vector<Eigen::Isometry3d> node_poses(const std::vector<MapNode>& nodes) {
  std::vector<Eigen::Isometry3d> out;
  out.reserve(nodes.size());
  for (const MapNode& n : nodes) out.push_back(n.T_map_base);
  return out;
}

}  // namespace fusionmap::mapping
