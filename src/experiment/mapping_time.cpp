// Experiment 4, mapping time (the paper's Fig. 5): each method maps the room along the mapping
// lap while a simulated operator intervenes whenever its odometry is lost (InterventionModel).
// The run is simulated in passes: each intervention, each longer wait and each extension of the
// simulated time is a new pass over the amended path; camera frames before the first change are
// kept, not rendered again.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <unordered_set>

#include "eval/align.hpp"
#include "experiment/experiment_common.hpp"
#include "experiment/paper_experiment.hpp"
#include "core/error.hpp"
#include "sim/camera_writer.hpp"
#include "sim/map_truth.hpp"
#include "sim/pose_helpers.hpp"

namespace fusionmap::experiment {

namespace fs = std::filesystem;

namespace {

OdometryStatus vo_status(const VoRun& vo) {
  OdometryStatus s;
  for (const VoStep& step : vo.steps) {
    s.t.push_back(step.t);
    s.ok.push_back(step.status != VoStatus::kLost);
  }
  return s;
}

}  // namespace

OdometryStatus fused_status(const fusion::FusionRun& f, double lost_std_m) {
  OdometryStatus s;
  for (const fusion::FusedSample& x : f.filtered) {
    const double std_m = std::sqrt(x.P(fusion::PlanarState::kX, fusion::PlanarState::kX) + x.P(fusion::PlanarState::kY, fusion::PlanarState::kY));
    s.t.push_back(x.t);
    s.ok.push_back(std_m <= lost_std_m);
  }
  return s;
}

namespace {

/// The base's VO over a run that changes between passes: the stream after each frame is kept, and
/// a pass resumes from the last frame before the change instead of starting again.
class ResumableVo {
 public:
  /// reset_when_lost: VoOptions::reset_when_lost (false: stays lost until it re-registers).
  explicit ResumableVo(bool reset_when_lost) : reset_when_lost_(reset_when_lost) {}
  VoRun run(const RgbdSequence& seq, const Dataset& d, double changed_from_s) {
    VoOptions opt;
    opt.max_rate_hz = 1.0;
    opt.use_gyro_prior = true;
    opt.reset_when_lost = reset_when_lost_;
    const GyroPrior gyro = camera_gyro_prior(d.calibration, d.imu, opt);
    std::size_t k = 0;
    while (k < seq.frames.size() && k < after_.size() && seq.frames[k].t < changed_from_s - 1e-9) ++k;
    after_.erase(after_.begin() + static_cast<std::ptrdiff_t>(k), after_.end());
    VoStream stream = k == 0 ? VoStream(seq.intrinsics, d.calibration, opt) : after_.back();
    for (; k < seq.frames.size(); ++k) {
      stream.process(seq.frames[k], seq.depth_scale, &gyro);
      after_.push_back(stream);
    }
    VoRun r = stream.run();
    r.gyro_prior = !gyro.empty();
    return r;
  }

 private:
  bool reset_when_lost_ = true;
  std::vector<VoStream> after_;  ///< The stream after frame k.
};

/// Whether the last `n` samples in [t0, t1] are all fine (and there are n).
bool relocalised(const OdometryStatus& s, double t0, double t1, int n) {
  int good = 0, seen = 0;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    if (s.t[i] < t0 - 1e-9 || s.t[i] > t1 + 1e-9) continue;
    ++seen;
    good = s.ok[i] ? good + 1 : 0;
  }
  return seen >= n && good >= n;
}

PathSegment straight(double m) {
  PathSegment s;
  s.type = PathSegment::Type::kStraight;
  s.length_m = m;
  return s;
}
PathSegment wait(double seconds) {
  PathSegment s;
  s.type = PathSegment::Type::kWait;
  s.duration_s = seconds;
  return s;
}

/// The surface cells each node's cloud covers at its pose (`poses[i]`), and the share of the
/// reachable cells covered after each node.
/// The surface cells a node's cloud covers at pose T (sorted, each once).
std::vector<std::uint64_t> node_cells(const mapping::MapNode& node, const Eigen::Isometry3d& T, const Scene& scene,
                                      double cell_m) {
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(node.cloud_in_base.size());
  for (const mapping::ColouredPoint& p : node.cloud_in_base) pts.push_back(T * p.p.cast<double>());
  return surface_cell_ids(scene, pts, cell_m, cell_m);
}

std::vector<std::pair<double, double>> coverage_curve(const mapping::MapRun& run,
                                                      const std::vector<Eigen::Isometry3d>& poses, const Scene& scene,
                                                      const std::vector<std::uint64_t>& reachable, double cell_m) {
  std::vector<std::pair<double, double>> curve;
  std::unordered_set<std::uint64_t> covered;
  for (std::size_t i = 0; i < run.nodes.size(); ++i) {
    for (std::uint64_t c : node_cells(run.nodes[i], poses[i], scene, cell_m)) {
      if (std::binary_search(reachable.begin(), reachable.end(), c)) covered.insert(c);
    }
    curve.emplace_back(run.nodes[i].t, reachable.empty() ? 0.0
                                                         : static_cast<double>(covered.size()) /
                                                               static_cast<double>(reachable.size()));
  }
  return curve;
}

/// The surface the camera sees along the first lap from the true poses: the cells of a map made
/// with the ground truth as its odometry.
std::vector<std::uint64_t> reachable_cells(const RgbdSequence& seq, const Dataset& d, double lap_end_s,
                                           const Scene& scene, double cell_m) {
  RgbdSequence lap = seq;
  std::erase_if(lap.frames, [&](const RgbdEntry& e) { return e.t > lap_end_s + 1e-6; });
  const mapping::MapRun truth = mapping::run_mapper(lap, d.calibration, mapping::OdometrySource(d.groundtruth, "truth"),
                                                    mapping::MapperOptions());
  std::vector<std::uint64_t> cells;
  for (std::size_t i = 0; i < truth.nodes.size(); ++i) {
    const std::vector<std::uint64_t> c = node_cells(truth.nodes[i], truth.optimized_pose(i), scene, cell_m);
    cells.insert(cells.end(), c.begin(), c.end());
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  return cells;
}

/// The camera stream of a pass whose plan is unchanged before `valid_until_s`: all its frames
/// rendered (`every_frame`: the VO reads each), or only those a method loads, on demand (the
/// mappers read their nodes' frames). Files from earlier passes
/// after valid_until_s are stale and removed. Either way each frame is the full render's.
RgbdSequence camera_pass(const Scenario& sc, uint64_t seed, const std::string& dir, int threads, double valid_until_s,
                         bool every_frame) {
  if (every_frame) {
    write_camera_stream(sc, seed, dir, threads, {}, valid_until_s, PngCompression::kStored);  // Scratch.
    return read_rgbd_sequence(dir);
  }
  auto stream = std::make_shared<const CameraStream>(sc, seed, dir, false, PngCompression::kStored);
  for (const auto& sub : {"rgb", "depth"}) {
    for (const fs::directory_entry& e : fs::directory_iterator(fs::path(dir) / sub)) {
      if (std::stod(e.path().stem().string()) >= valid_until_s - 1e-9) fs::remove(e.path());
    }
  }
  return on_demand_sequence(stream, dir);
}

}  // namespace

// `reachable` is filled on the first pass when empty (the proposed method runs first; its first
// pass drives the lap without interventions).
MappingTimeRun mapping_run(const std::string& method, uint64_t seed, const InterventionModel& model,
                           const std::string& dir, int threads, std::vector<std::uint64_t>& reachable,
                           const std::function<void(const std::string&)>& say) {
  const bool proposed = method == "proposed", truth_odometry = method == kTruth1Hz;
  Scenario sc = load_scenario(resolve_scenario(model.scenario));
  sc.camera.rate_hz = proposed ? 10.0 : 1.0;
  const std::vector<PathSegment> lap = sc.path;
  std::vector<PathSegment> plan;
  for (int k = 0; k < model.max_laps; ++k) plan.insert(plan.end(), lap.begin(), lap.end());
  const auto path_end = [&](const std::vector<PathSegment>& path) {
    Scenario s = sc;
    s.path = path;
    return scenario_path_end(s, seed);
  };
  const double prefix_s = path_end({}), lap_end_s = path_end(lap), lap_s = lap_end_s - prefix_s;
  double horizon_s = lap_end_s + (model.horizon_laps - 1.0) * lap_s;
  const Scene scene(sc.world);

  MappingTimeRun out;
  out.method = method;
  out.seed = seed;
  fs::remove_all(dir);
  fs::create_directories(dir);
  double rendered_until = 0.0;  // Frames before this are valid for the current plan.
  const bool need_reachable = reachable.empty();
  ResumableVo resumable(method != kBaseStaysLost);
  std::size_t wait_index = 0;   // Plan index of the last intervention's wait.
  for (;;) {
    horizon_s = std::min(horizon_s, path_end(plan));
    sc.path = plan;
    sc.duration_s = horizon_s;
    const SimulationResult sim = simulate(sc, seed);
    write_calibration((fs::path(dir) / "calibration.yaml").string(), sim.dataset.calibration);  // Camera, depth scale.
    // Only the VO reads every frame; the mappers read their nodes'.
    const RgbdSequence seq = camera_pass(sc, seed, dir, threads, rendered_until, !proposed && !truth_odometry);
    const double changed_from_s = rendered_until;
    rendered_until = horizon_s;
    ++out.passes;
    VoRun vo;
    fusion::FusionRun fused;
    OdometryStatus status;
    if (proposed) {
      fused = fuse(sim.dataset);
      status = fused_status(fused, model.proposed_lost_std_m);
    } else if (truth_odometry) {
      for (const StampedPose& p : sim.dataset.groundtruth) {  // Never lost.
        status.t.push_back(p.t);
        status.ok.push_back(true);
      }
    } else {
      vo = resumable.run(seq, sim.dataset, changed_from_s);
      status = vo_status(vo);
    }
    if (need_reachable && out.passes == 1) reachable = reachable_cells(seq, sim.dataset, lap_end_s, scene, model.cell_m);

    // The last intervention's wait: longer, until the odometry has re-localised.
    if (!out.interventions.empty()) {
      Intervention& iv = out.interventions.back();
      const double wait_end = iv.resume_s - segment_duration(straight(model.backup_m), sc.limits);
      if (!relocalised(status, wait_end - iv.wait_s, wait_end, model.relocalised_samples)) {
        if (iv.wait_s + model.wait_step_s <= model.max_wait_s + 1e-9) {
          iv.wait_s += model.wait_step_s;
          iv.resume_s += model.wait_step_s;
          plan[wait_index] = wait(iv.wait_s);
          horizon_s += model.wait_step_s;
          rendered_until = std::min(rendered_until, wait_end);
          continue;
        }
        iv.relocalised = false;
      }
    }
    // The next loss after the robot drove on (and after the odometry first had a pose: starting
    // up is not a loss): stop at the end of that move and intervene.
    double after = out.interventions.empty() ? -1.0 : out.interventions.back().resume_s;
    for (std::size_t i = 0; i < status.t.size(); ++i) {
      if (status.ok[i]) {
        after = std::max(after, status.t[i] - 1e-6);
        break;
      }
    }
    std::size_t lost = status.t.size();
    for (std::size_t i = 0; i < status.t.size(); ++i) {
      if (status.t[i] > after + 1e-9 && !status.ok[i]) {
        lost = i;
        break;
      }
    }
    // The operator gives up after max_failed_waits interventions in a row that did not re-localise.
    int failed_in_a_row = 0;
    for (auto it = out.interventions.rbegin(); it != out.interventions.rend() && !it->relocalised; ++it) ++failed_in_a_row;
    out.gave_up = model.max_failed_waits > 0 && failed_in_a_row >= model.max_failed_waits;
    if (lost < status.t.size() && static_cast<int>(out.interventions.size()) < model.max_interventions && !out.gave_up) {
      // The pieces of the whole plan (the simulated horizon may end before it), which are the
      // start prefix's, then one per plan segment (none takes zero time).
      Scenario whole = sc;
      whole.duration_s = path_end(plan) - 1e-6;
      const std::vector<double> ends = scenario_ground_truth(whole, seed).piece_end_times();
      if (ends.size() < plan.size()) {
        throw Error(fmt::format("mapping time: {} pieces for a plan of {} segments", ends.size(), plan.size()));
      }
      const std::size_t piece = static_cast<std::size_t>(
          std::lower_bound(ends.begin(), ends.end(), status.t[lost] - 1e-9) - ends.begin());
      const std::ptrdiff_t prefix_pieces = static_cast<std::ptrdiff_t>(ends.size()) - static_cast<std::ptrdiff_t>(plan.size());
      const std::size_t insert_at = static_cast<std::size_t>(std::max<std::ptrdiff_t>(
          0, static_cast<std::ptrdiff_t>(std::min(piece, ends.size() - 1)) - prefix_pieces + 1));
      Intervention iv;
      iv.t_lost_s = status.t[lost];
      iv.t_stop_s = ends[std::min(piece, ends.size() - 1)];
      iv.wait_s = model.min_wait_s;
      const double backup_s = segment_duration(straight(model.backup_m), sc.limits);
      iv.resume_s = iv.t_stop_s + 2 * backup_s + iv.wait_s;
      plan.insert(plan.begin() + static_cast<std::ptrdiff_t>(insert_at),
                  {straight(-model.backup_m), wait(iv.wait_s), straight(model.backup_m)});
      wait_index = insert_at + 1;
      horizon_s += 2 * backup_s + iv.wait_s;
      rendered_until = std::min(rendered_until, iv.t_stop_s);
      out.interventions.push_back(iv);
      if (say) say(fmt::format("  {} seed {}: odometry lost at {:.1f} s, intervention {} at {:.1f} s", method, seed,
                               iv.t_lost_s, out.interventions.size(), iv.t_stop_s));
      continue;
    }
    // No more losses: map, and see when the map covered enough.
    const Trajectory& gt = sim.dataset.groundtruth;
    const mapping::OdometrySource odom =
        proposed ? fused_odometry(fused, (fs::path(dir) / "fused.csv").string())
                 : truth_odometry ? mapping::OdometrySource(gt, "truth")
                         : mapping::OdometrySource(started_at_truth(vo_trajectory(vo), gt), "vo");
    const mapping::MapRun map = mapping::run_mapper(seq, sim.dataset.calibration, odom, mapping::MapperOptions());
    const GroundTruth truth = scenario_ground_truth(sc, seed);
    std::vector<Eigen::Isometry3d> true_poses;
    for (const mapping::MapNode& n : map.nodes) true_poses.push_back(T_map_base(truth.at(n.t)));
    out.coverage_curve = coverage_curve(map, mapping::optimized_poses(map), scene, reachable, model.cell_m);
    out.data_coverage_curve = coverage_curve(map, true_poses, scene, reachable, model.cell_m);
    out.nodes = map.nodes.size();
    out.plan = plan;
    out.reachable_cells = static_cast<long>(reachable.size());
    out.simulated_s = horizon_s;
    const auto first_at = [&](const std::vector<std::pair<double, double>>& curve, double& t_done) {
      t_done = horizon_s;
      for (const auto& [t, share] : curve) {
        if (share >= model.coverage) {
          t_done = t;
          return true;
        }
      }
      return false;
    };
    out.final_coverage = out.coverage_curve.empty() ? 0.0 : out.coverage_curve.back().second;
    out.final_data_coverage = out.data_coverage_curve.empty() ? 0.0 : out.data_coverage_curve.back().second;
    out.done = first_at(out.coverage_curve, out.mapping_time_s);
    out.data_done = first_at(out.data_coverage_curve, out.data_time_s);
    // One lap and the interventions in it: the lap's end, moved on by each intervention that
    // stopped the robot before it.
    out.one_lap_end_s = lap_end_s;
    for (const Intervention& iv : out.interventions) {
      if (iv.t_stop_s <= out.one_lap_end_s + 1e-9) out.one_lap_end_s += iv.resume_s - iv.t_stop_s;
    }
    out.data_time_to.clear();
    for (double share : {0.5, 0.8, 0.9}) {
      double t_share = -1.0;
      for (const auto& [t, c] : out.data_coverage_curve) {
        if (c >= share) {
          t_share = t;
          break;
        }
      }
      out.data_time_to.emplace_back(share, t_share);
    }
    // Driven on until the data is complete (or the laps run out).
    if (out.data_done || out.gave_up || horizon_s >= path_end(plan) - 1e-9) break;
    horizon_s += model.extend_laps * lap_s;
    if (say) say(fmt::format("  {} seed {}: data {:.1f} % complete at {:.1f} s, driving on", method, seed,
                             100 * out.final_data_coverage, out.simulated_s));
  }
  fs::remove_all(dir);
  return out;
}

std::vector<MappingTimeRun> mapping_time_runs(uint64_t seed, const InterventionModel& model, const std::string& work,
                                              int threads, const std::function<void(const std::string&)>& progress) {
  std::vector<std::uint64_t> reachable;
  std::vector<MappingTimeRun> out;
  out.push_back(mapping_run("proposed", seed, model, work, threads, reachable, progress));
  out.push_back(mapping_run("base", seed, model, work, threads, reachable, progress));
  out.push_back(mapping_run(kTruth1Hz, seed, model, work, threads, reachable, progress));
  out.push_back(mapping_run(kBaseStaysLost, seed, model, work, threads, reachable, progress));
  return out;
}

}  // namespace fusionmap::experiment
