// What the experiments' runs share (experiment_common.hpp).
#include "experiment/experiment_common.hpp"

#include <cmath>
#include <filesystem>

#include "eval/align.hpp"
#include "io/csv.hpp"
#include "sim/camera_writer.hpp"

namespace fusionmap::experiment {

namespace fs = std::filesystem;

Rendered::Rendered(const std::string& d, Scenario s, uint64_t seed, double camera_hz, int threads, double prefetch_hz,
                   bool in_memory)
    : dir(d), sc(std::move(s)) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  sc.camera.rate_hz = camera_hz;
  sim = simulate(sc, seed);
  write_simulation(dir, sim, "experiment", seed);
  // A scratch dataset: its PNGs stored uncompressed (read back once or twice, then removed).
  camera = std::make_shared<const CameraStream>(sc, seed, dir, in_memory, PngCompression::kStored);
  if (in_memory) prefetch_hz = 0;
  if (prefetch_hz < 0) prefetch_hz = camera_hz;
  if (prefetch_hz > 0) {
    const int step = std::max(1, static_cast<int>(std::lround(camera_hz / prefetch_hz)));
    std::vector<int> ks;
    for (int k = 0; k < camera->size(); k += step) ks.push_back(k);
    render_frames(*camera, ks, threads);
  }
  seq = on_demand_sequence(camera, dir);
}

Rendered::~Rendered() { fs::remove_all(dir); }

Scenario scenario(const std::string& name, double duration_s) {
  Scenario sc = load_scenario(resolve_scenario(name));
  sc.duration_s = duration_s;
  return sc;
}

VoRun base_vo(const RgbdSequence& seq, const Dataset& d, double rate_hz) {
  VoOptions vo;
  vo.max_rate_hz = rate_hz;
  vo.use_gyro_prior = true;
  return run_vo(seq, d.calibration, d.imu, vo);
}

mapping::OdometrySource fused_odometry(const fusion::FusionRun& f, const std::string& csv_path) {
  mapping::OdometrySource odom(fusion::to_trajectory(f.filtered), "fused.tum");
  write_text_file(csv_path, fusion::format_diagnostics(f.filtered));
  odom.set_covariances(mapping::read_odometry_covariance(csv_path, true));
  return odom;
}

fusion::FusionRun fuse(const Dataset& d) {
  fusion::RunOptions ro;
  ro.relative_motion = true;
  return fusion::run_fusion(d, fusion::default_fusion_config(), ro);
}

Trajectory smoothed(const Dataset& d) {
  fusion::RunOptions ro;
  ro.smooth = true;
  return fusion::to_trajectory(fusion::run_fusion(d, fusion::default_fusion_config(), ro).smoothed);
}

Trajectory ranges_coupled(const Dataset& d) {
  fusion::FusionConfig cfg = fusion::default_fusion_config();
  cfg.ips.mode = "ranges";
  return fusion::to_trajectory(fusion::run_fusion(d, cfg).filtered);
}

AteResult ate(const Trajectory& gt, const Trajectory& est, AlignMode mode) {
  AteOptions o;
  o.align = mode;
  return compute_ate(gt, est, o);
}

Trajectory node_odometry(const mapping::MapRun& run) {
  Trajectory t;
  for (const mapping::MapNode& n : run.nodes) t.push_back(StampedPose::at(n.t, n.T_map_base));
  return t;
}

Trajectory node_trajectory(const mapping::MapRun& run) {
  Trajectory t;
  for (std::size_t i = 0; i < run.nodes.size(); ++i) t.push_back(StampedPose::at(run.nodes[i].t, run.optimized_pose(i)));
  return t;
}

}  // namespace fusionmap::experiment
