// The runs of experiments 1-3: render a scenario, run both methods, score them against the truth.
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <mutex>
#include <numeric>

#include <opencv2/core/utility.hpp>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "eval/align.hpp"
#include "eval/metrics.hpp"
#include "experiment/experiment_common.hpp"
#include "experiment/paper_experiment.hpp"
#include "fusion/runner.hpp"
#include "io/csv.hpp"
#include "mapping/mapper.hpp"
#include "sim/camera_writer.hpp"
#include "sim/map_truth.hpp"
#include "sim/simulator.hpp"
#include "vo/vo_runner.hpp"

namespace fusionmap::experiment {

namespace fs = std::filesystem;

/// Experiment 1's camera with the effects of a real one (docs/camera.md): 3 % gain steps every
/// 2 s, 10 % mains flicker, correlated depth error as large as the per-pixel one.
void with_camera_effects(Scenario& sc) {
  sc.camera.gain_step_std = 0.03;
  sc.camera.flicker_amplitude = 0.1;
  sc.camera.depth_correlated_ratio = 1.0;
}

RestRun rest_run(const std::string& method, uint64_t seed, double duration_s, const std::string& work, int threads) {
  Scenario sc = scenario("stationary", duration_s);
  if (method == kBaseCameraEffects) with_camera_effects(sc);
  Rendered r(work, sc, seed, 1.0, threads);
  const Trajectory& gt = r.sim.dataset.groundtruth;
  Trajectory est;
  if (method != "proposed") {
    est = started_at_truth(vo_trajectory(base_vo(r.seq, r.sim.dataset)), gt);
  } else {
    est = fusion::to_trajectory(fuse(r.sim.dataset).filtered);
  }
  const AteResult a = ate(gt, est, AlignMode::kNone);
  std::vector<Eigen::Vector3d> p;
  for (const StampedPose& s : a.est_aligned) p.push_back(s.p);
  RestRun out;
  out.method = method;
  out.seed = seed;
  out.stats = analyse_stationary(a.t, a.error_vectors_m, p);
  out.t = a.t;
  out.error_m = a.error_vectors_m;
  out.gt = a.gt_matched;
  out.est = est;
  return out;
}

/// The map of a run as a 3D view: its cloud at the optimised poses, the truth and the optimised
/// trajectory, the grid.
viewer::MapView map_view(const std::string& name, const mapping::MapRun& run, const mapping::MapperOptions& opt,
                         const Trajectory& gt, std::size_t points) {
  const std::vector<Eigen::Isometry3d> poses = mapping::optimized_poses(run);
  const mapping::Cloud cloud = mapping::assemble_cloud(run.nodes, poses, opt.cloud);
  std::vector<mapping::LocalGrid> locals;
  for (const mapping::MapNode& n : run.nodes) locals.push_back(n.grid);
  const mapping::GlobalGrid grid = mapping::assemble_grid(locals, poses, opt.grid);
  return viewer::from_map(name, cloud, {{"ground truth", "#777777", gt}, {"optimised", "#cc3333", node_trajectory(run)}},
                          &grid, points);
}

namespace {
/// The ATE after SE(3) alignment, or -1 where the path is a straight line (a short run's first
/// move): the rotation about it is then undetermined.
double ate_se3_or_none(const Trajectory& gt, const Trajectory& est) {
  try {
    return ate(gt, est, AlignMode::kSE3).translation_m.mean;
  } catch (const Error& e) {
    if (std::string(e.what()).find("collinear") == std::string::npos) throw;
    return -1.0;
  }
}
}  // namespace

TrajectoryRun trajectory_run(const std::string& setting, uint64_t seed, double duration_s, const std::string& work,
                             int threads, std::vector<viewer::MapView>* views, std::size_t view_points) {
  // The camera runs at 10 Hz, the proposed mapper's rate. The 1 Hz frames (the base's VO) are
  // rendered at once, the mappers' nodes as they are made.
  Rendered r(work, scenario(setting, duration_s), seed, 10.0, threads, 1.0);
  const Trajectory& gt = r.sim.dataset.groundtruth;
  TrajectoryRun out;
  out.setting = setting;
  out.seed = seed;
  out.v_mps = r.sc.limits.v_max_mps;
  out.w_radps = r.sc.limits.omega_max_radps;
  const VoRun vo = base_vo(r.seq, r.sim.dataset);
  out.base_losses = vo.losses;
  const Trajectory base = started_at_truth(vo_trajectory(vo), gt);
  const fusion::FusionRun fused = fuse(r.sim.dataset);
  const Trajectory proposed = fusion::to_trajectory(fused.filtered);
  const AteResult ab = ate(gt, base, AlignMode::kNone), ap = ate(gt, proposed, AlignMode::kNone);
  out.base_ate_m = ab.translation_m.mean;
  out.proposed_ate_m = ap.translation_m.mean;
  out.proposed_smoothed_ate_m = ate(gt, smoothed(r.sim.dataset), AlignMode::kNone).translation_m.mean;
  out.proposed_ranges_ate_m = ate(gt, ranges_coupled(r.sim.dataset), AlignMode::kNone).translation_m.mean;
  out.gt = gt;
  out.base = base;
  out.proposed = proposed;
  const mapping::MapperOptions opt;
  const mapping::MapRun mb = mapping::run_mapper(r.seq, r.sim.dataset.calibration, mapping::OdometrySource(base, "vo"), opt);
  const mapping::MapRun mp = mapping::run_mapper(r.seq, r.sim.dataset.calibration,
                                                 fused_odometry(fused, (fs::path(work) / "fused.csv").string()), opt);
  out.base_map = node_trajectory(mb);
  out.proposed_map = node_trajectory(mp);
  out.base_map_ate_m = ate(gt, out.base_map, AlignMode::kNone).translation_m.mean;
  out.proposed_map_ate_m = ate(gt, out.proposed_map, AlignMode::kNone).translation_m.mean;
  out.base_ate_se3_m = ate_se3_or_none(gt, base);
  out.proposed_ate_se3_m = ate_se3_or_none(gt, proposed);
  // At the nodes: the odometry each mapper was given there against where its final graph put them.
  out.base_map_odometry = node_odometry(mb);
  out.proposed_map_odometry = node_odometry(mp);
  out.base_vs_own_map_m = ate(out.base_map, out.base_map_odometry, AlignMode::kNone).translation_m.mean;
  out.proposed_vs_own_map_m = ate(out.proposed_map, out.proposed_map_odometry, AlignMode::kNone).translation_m.mean;
  if (views) views->push_back(map_view(fmt::format("{}, proposed (seed {})", setting, seed), mp, opt, gt, view_points));
  return out;
}

FullRateRun full_rate_run(const std::string& setting, uint64_t seed, double duration_s, const std::string& work,
                          int threads) {
  // Every 30 Hz frame is rendered, in memory as the VO loads it (the same scenario and seed as the
  // trajectory run: the other sensors' data does not depend on the camera's rate).
  Rendered r(work, scenario(setting, duration_s), seed, 30.0, threads, 0.0, true);
  const Trajectory& gt = r.sim.dataset.groundtruth;
  const VoRun vo = base_vo(r.seq, r.sim.dataset, 30.0);
  FullRateRun out;
  out.losses = vo.losses;
  out.base = started_at_truth(vo_trajectory(vo), gt);
  out.ate_m = ate(gt, out.base, AlignMode::kNone).translation_m.mean;
  // Its mapper at 1 Hz, the paper's base's map-update rate (its nodes' frames rendered again).
  mapping::MapperOptions opt;
  opt.nodes.detection_rate_hz = 1.0;
  const mapping::MapRun m = mapping::run_mapper(r.seq, r.sim.dataset.calibration, mapping::OdometrySource(out.base, "vo"), opt);
  out.map = node_trajectory(m);
  out.map_ate_m = ate(gt, out.map, AlignMode::kNone).translation_m.mean;
  out.map_odometry = node_odometry(m);
  out.vs_own_map_m = ate(out.map, out.map_odometry, AlignMode::kNone).translation_m.mean;
  return out;
}

namespace {
DensityMethod density_of(const mapping::MapRun& run, const mapping::MapperOptions& opt, const Scene& scene,
                         mapping::Cloud& cloud) {
  DensityMethod d;
  d.nodes = run.nodes.size();
  d.raw_points = run.raw_points();
  cloud = mapping::assemble_cloud(run.nodes, mapping::optimized_poses(run), opt.cloud);
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(cloud.size());
  for (const mapping::ColouredPoint& p : cloud) pts.push_back(p.p.cast<double>());
  d.points = static_cast<long>(pts.size());
  d.covered_cells = covered_surface_cells(scene, pts);
  const CloudAccuracy a = cloud_accuracy(scene, pts);
  d.mean_m = a.mean_m;
  d.p95_m = a.p95_m;
  return d;
}
}  // namespace

namespace {
/// The scan's frames within [t0, t1].
RgbdSequence window(const RgbdSequence& all, double t0, double t1) {
  RgbdSequence seq = all;
  std::erase_if(seq.frames, [&](const RgbdEntry& e) { return e.t < t0 - 1e-6 || e.t > t1 + 1e-6; });
  return seq;
}
}  // namespace

DensityRun density_run(uint64_t seed, double t0, double t1, double t2, double t3, const std::string& work, int threads,
                       std::vector<viewer::MapView>* views, std::size_t view_points) {
  Rendered r(work, scenario("scan", std::max(t1, t3) + 1.0), seed, 10.0, threads, 1.0);
  const Scene scene(r.sc.world);
  const Calibration& calib = r.sim.dataset.calibration;
  const mapping::OdometrySource base(started_at_truth(vo_trajectory(base_vo(r.seq, r.sim.dataset)), r.sim.dataset.groundtruth), "vo");
  const fusion::FusionRun fused = fuse(r.sim.dataset);
  const mapping::OdometrySource proposed = fused_odometry(fused, (fs::path(work) / "fused.csv").string());
  const RgbdSequence seq = window(r.seq, t0, t1), late = window(r.seq, t2, t3);
  mapping::MapperOptions defaults, every;
  every.nodes.linear_update_m = every.nodes.angular_update_rad = 0.0;
  DensityRun out;
  out.seed = seed;
  out.heading_decided_s = fused.heading_hypotheses_left == 1 ? fused.heading_decided_at : -1.0;
  const mapping::MapRun mb = mapping::run_mapper(seq, calib, base, defaults);
  const mapping::MapRun mp = mapping::run_mapper(seq, calib, proposed, defaults);
  out.base = density_of(mb, defaults, scene, out.base_cloud);
  out.proposed = density_of(mp, defaults, scene, out.proposed_cloud);
  if (views) {
    const Trajectory& gt = r.sim.dataset.groundtruth;
    views->push_back(map_view(fmt::format("scan, base: VO 1 Hz (seed {})", seed), mb, defaults, gt, view_points));
    views->push_back(map_view(fmt::format("scan, proposed: EKF 10 Hz (seed {})", seed), mp, defaults, gt, view_points));
  }
  out.proposed_no_thresholds =
      density_of(mapping::run_mapper(seq, calib, proposed, every), every, scene, out.proposed_no_thresholds_cloud);
  mapping::Cloud unused;
  out.base_no_thresholds = density_of(mapping::run_mapper(seq, calib, base, every), every, scene, unused);
  out.late_base = density_of(mapping::run_mapper(late, calib, base, defaults), defaults, scene, unused);
  out.late_proposed = density_of(mapping::run_mapper(late, calib, proposed, defaults), defaults, scene, unused);
  return out;
}

StressRun stress_run(const std::string& name, uint64_t seed, double duration_s, const std::string& work, int threads) {
  Scenario sc = scenario("ips_outage", duration_s);
  StressRun out;
  out.name = name;
  out.seed = seed;
  out.description = "v 0.3 m/s, w 0.78 rad/s, no IPS from 20 to 30 s";
  if (name == "ips_outage_heavy") {
    // Multipath on one range of 15 % of the fixes, dropout bursts 5 times as often, and a
    // second outage.
    sc.ips.outlier_prob = 0.15;
    sc.ips.dropout_prob = 0.05;
    sc.ips.outages.emplace_back(std::min(40.0, duration_s - 5.0), std::min(45.0, duration_s));
    out.description = fmt::format("as ips_outage, and no IPS from {:.0f} to {:.0f} s, multipath on 15 % of the fixes, "
                                  "dropout bursts at 5 % of the emissions",
                                  sc.ips.outages.back().first, sc.ips.outages.back().second);
  }
  Rendered r(work, sc, seed, 1.0, threads);
  const Trajectory& gt = r.sim.dataset.groundtruth;
  out.base_ate_m = ate(gt, started_at_truth(vo_trajectory(base_vo(r.seq, r.sim.dataset)), gt), AlignMode::kNone).translation_m.mean;
  out.proposed_ate_m = ate(gt, fusion::to_trajectory(fuse(r.sim.dataset).filtered), AlignMode::kNone).translation_m.mean;
  out.proposed_smoothed_ate_m = ate(gt, smoothed(r.sim.dataset), AlignMode::kNone).translation_m.mean;
  out.proposed_ranges_ate_m = ate(gt, ranges_coupled(r.sim.dataset), AlignMode::kNone).translation_m.mean;
  out.ips_dropped = r.sim.ips_dropped;
  out.ips_outliers = r.sim.ips_outliers;
  out.ips_emissions = r.sim.ips_emissions;
  return out;
}

namespace {

/// One run of the experiments: its progress label, its relative cost (the longest start first, so
/// that the threads finish together) and its work, given its scratch directory and rendering
/// threads.
struct Job {
  std::string label;
  double cost = 1.0;
  std::function<void(const std::string& work, int threads)> run;
};

/// Runs the jobs, the costliest first, `threads` at a time (0: every core), each in its own
/// directory under `scratch`, and reports each one's start and end with the elapsed time.
void run_jobs(const std::vector<Job>& jobs, int threads, const std::string& scratch,
              const std::function<void(const std::string&)>& say) {
  const auto wall0 = std::chrono::steady_clock::now();
  const auto since = [](std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  // The runs share the cores: each renders on one thread when several run at once.
  const int workers = resolve_threads(threads);
  const int inner_threads = workers > 1 ? 1 : threads;
  // Each run on one core when several run at once: OpenCV's own worker threads would only
  // compete with the other runs (measured: 13 % less CPU for the same work on 2 cores).
  struct OpenCvThreads {
    int before = cv::getNumThreads();
    explicit OpenCvThreads(int n) { cv::setNumThreads(n); }
    ~OpenCvThreads() { cv::setNumThreads(before); }
  };
  const OpenCvThreads cv_threads(workers > 1 ? 1 : cv::getNumThreads());
  std::vector<int> order(jobs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return jobs[a].cost > jobs[b].cost; });
  std::atomic<int> started{0}, finished{0};
  const int n = static_cast<int>(jobs.size());
  parallel_for(order, workers, [&](int i) {
    const int id = ++started;
    say(fmt::format("[{:4.0f} s] run {}/{} started: {}", since(wall0), id, n, jobs[i].label));
    const auto t0 = std::chrono::steady_clock::now();
    jobs[i].run((fs::path(scratch) / fmt::format("run{}", i)).string(), inner_threads);
    say(fmt::format("[{:4.0f} s] run {}/{} done in {:.0f} s ({} of {} done)", since(wall0), id, n, since(t0), ++finished, n));
  });
}


/// What the runs write besides PaperResults' own vectors, merged into it once they are done.
struct Outputs {
  std::vector<FullRateRun> full_rate;  ///< Per trajectory run (ate_m < 0: not run).
  std::vector<viewer::MapView> trajectory_views, density_views;
  std::vector<std::vector<MappingTimeRun>> mapping;  ///< Per seed: proposed, base, truth at 1 Hz, base staying lost.
};

using Say = std::function<void(const std::string&)>;

// Each add_* appends one experiment's runs. A run writes only its own slot, sized here, so the
// results do not depend on the order the threads take the runs in. The lambdas hold references
// to res, opt and out (which outlive the runs) and copies of everything else.

void add_rest_runs(const PaperOptions& opt, int seeds, PaperResults& res, std::vector<Job>& jobs) {
  const std::vector<std::string> methods{"base", "proposed", kBaseCameraEffects};
  const int n = static_cast<int>(methods.size());
  res.rest.resize(n * seeds);
  for (int k = 0; k < seeds; ++k) {
    const uint64_t seed = opt.first_seed + static_cast<uint64_t>(k);
    for (int m = 0; m < n; ++m) {
      const std::string method = methods[m];
      jobs.push_back({fmt::format("experiment 1 (at rest, {:.0f} s): {} seed {}", res.rest_duration_s, method, seed), 4.0,
                      [&res, slot = n * k + m, method, seed](const std::string& work, int threads) {
                        res.rest[slot] = rest_run(method, seed, res.rest_duration_s, work, threads);
                      }});
    }
  }
}

void add_trajectory_runs(const PaperOptions& opt, int seeds, PaperResults& res, Outputs& out, std::vector<Job>& jobs) {
  const std::vector<std::string> settings{"paper_v015_w039", "paper_v015_w078", "paper_v030_w039", "paper_v030_w078"};
  res.trajectory.resize(settings.size() * seeds);
  out.full_rate.resize(settings.size() * seeds);
  for (std::size_t s = 0; s < settings.size(); ++s) {
    const std::string setting = settings[s];
    const bool fastest = setting == "paper_v030_w078";  // Its first seed's proposed map is a view of the report.
    for (int k = 0; k < seeds; ++k) {
      const uint64_t seed = opt.first_seed + static_cast<uint64_t>(k);
      const std::size_t slot = s * seeds + k;
      // Every run maps with both methods.
      std::vector<viewer::MapView>* views = fastest && k == 0 ? &out.trajectory_views : nullptr;
      jobs.push_back({fmt::format("experiment 2 (trajectory, {:.0f} s): {} seed {}, with the mapper",
                                  res.trajectory_duration_s, setting, seed),
                      20.0, [&res, &opt, slot, setting, seed, views](const std::string& work, int threads) {
                        res.trajectory[slot] = trajectory_run(setting, seed, res.trajectory_duration_s, work, threads,
                                                              views, opt.view_points);
                      }});
      // The base at the camera's full 30 Hz as well, its mapper at 1 Hz (quick: the fastest setting only).
      if (opt.quick && !fastest) continue;
      jobs.push_back({fmt::format("experiment 2 (trajectory, {:.0f} s): {} seed {}, the base at 30 Hz",
                                  res.trajectory_duration_s, setting, seed),
                      100.0, [&res, &out, slot, setting, seed](const std::string& work, int threads) {
                        out.full_rate[slot] = full_rate_run(setting, seed, res.trajectory_duration_s, work, threads);
                      }});
    }
  }
}

void add_density_runs(const PaperOptions& opt, int seeds, PaperResults& res, Outputs& out, std::vector<Job>& jobs) {
  res.density.resize(seeds);
  for (int k = 0; k < seeds; ++k) {
    const uint64_t seed = opt.first_seed + static_cast<uint64_t>(k);
    std::vector<viewer::MapView>* views = k == 0 ? &out.density_views : nullptr;
    jobs.push_back({fmt::format("experiment 3 (map density, the scan from {:.0f} to {:.0f} s and from {:.0f} to {:.0f} s): seed {}",
                                res.scan_start_s, res.scan_end_s, res.late_scan_start_s, res.late_scan_end_s, seed),
                    6.0, [&res, &opt, k, seed, views](const std::string& work, int threads) {
                      res.density[k] = density_run(seed, res.scan_start_s, res.scan_end_s, res.late_scan_start_s,
                                                   res.late_scan_end_s, work, threads, views, opt.view_points);
                    }});
  }
}

void add_stress_runs(const PaperOptions& opt, int seeds, PaperResults& res, std::vector<Job>& jobs) {
  const std::vector<std::string> names{"ips_outage", "ips_outage_heavy"};
  res.stress.resize(names.size() * seeds);
  for (std::size_t s = 0; s < names.size(); ++s) {
    for (int k = 0; k < seeds; ++k) {
      const uint64_t seed = opt.first_seed + static_cast<uint64_t>(k);
      jobs.push_back({fmt::format("beyond the paper (IPS trouble, {:.0f} s): {} seed {}", res.stress_duration_s, names[s], seed),
                      8.0, [&res, slot = s * seeds + k, name = names[s], seed](const std::string& work, int threads) {
                        res.stress[slot] = stress_run(name, seed, res.stress_duration_s, work, threads);
                      }});
    }
  }
}

void add_mapping_time_runs(const PaperOptions& opt, int seeds, PaperResults& res, Outputs& out, const Say& say,
                           std::vector<Job>& jobs) {
  out.mapping.resize(seeds);
  for (int k = 0; k < seeds; ++k) {
    const uint64_t seed = opt.first_seed + static_cast<uint64_t>(k);
    jobs.push_back({fmt::format("experiment 4 (mapping time, up to {} laps of {:.0f} s): seed {}", res.mapping_model.max_laps,
                                res.lap_s, seed),
                    90.0, [&res, &out, &say, k, seed](const std::string& work, int threads) {
                      out.mapping[k] = mapping_time_runs(seed, res.mapping_model, work, threads, say);
                      for (const MappingTimeRun& m : out.mapping[k]) {
                        say(fmt::format("  {} seed {}: data {} ({:.1f} %), map {} ({:.1f} %), {} interventions", m.method,
                                        m.seed, m.data_done ? fmt::format("complete at {:.1f} s", m.data_time_s) : "not complete",
                                        100 * m.final_data_coverage,
                                        m.done ? fmt::format("complete at {:.1f} s", m.mapping_time_s) : "not complete",
                                        100 * m.final_coverage, m.interventions.size()));
                      }
                    }});
  }
}

/// Experiment 4's stress run: the proposed on the lap with a 45 s IPS outage, the first seed.
void add_mapping_stress_run(const PaperOptions& opt, PaperResults& res, const Say& say, std::vector<Job>& jobs) {
  res.mapping_stress.resize(1);
  InterventionModel model = res.mapping_model;
  model.scenario = kMappingOutageScenario;
  const uint64_t seed = opt.first_seed;
  jobs.push_back({fmt::format("experiment 4, stress: the proposed with a 45 s IPS outage on the lap, seed {}", seed), 40.0,
                  [&res, &say, model, seed](const std::string& work, int threads) {
                    std::vector<std::uint64_t> reachable;
                    res.mapping_stress[0] = mapping_run("proposed", seed, model, work, threads, reachable, say);
                    const MappingTimeRun& m = res.mapping_stress[0];
                    say(fmt::format("  proposed with the IPS outage, seed {}: data {} ({:.1f} %), {} interventions", seed,
                                    m.data_done ? fmt::format("complete at {:.1f} s", m.data_time_s) : "not complete",
                                    100 * m.final_data_coverage, m.interventions.size()));
                  }});
}

/// The runs' other outputs into res: the 30 Hz base into its trajectory runs, the views in
/// report order, the mapping-time runs per seed.
void merge(Outputs& out, PaperResults& res) {
  for (std::size_t i = 0; i < out.full_rate.size(); ++i) {
    if (out.full_rate[i].ate_m < 0) continue;
    res.trajectory[i].base_30hz_ate_m = out.full_rate[i].ate_m;
    res.trajectory[i].base_30hz_losses = out.full_rate[i].losses;
    res.trajectory[i].base_30hz = std::move(out.full_rate[i].base);
    res.trajectory[i].base_30hz_map_ate_m = out.full_rate[i].map_ate_m;
    res.trajectory[i].base_30hz_vs_own_map_m = out.full_rate[i].vs_own_map_m;
    res.trajectory[i].base_30hz_map = std::move(out.full_rate[i].map);
    res.trajectory[i].base_30hz_map_odometry = std::move(out.full_rate[i].map_odometry);
  }
  res.views = std::move(out.trajectory_views);
  for (viewer::MapView& v : out.density_views) res.views.push_back(std::move(v));
  for (std::vector<MappingTimeRun>& runs : out.mapping) {
    for (MappingTimeRun& m : runs) res.mapping_time.push_back(std::move(m));
  }
}

}  // namespace

PaperResults run_paper_experiments(const PaperOptions& opt, const std::function<void(const std::string&)>& progress) {
  const auto wall0 = std::chrono::steady_clock::now();
  PaperResults res;
  res.options = opt;
  const int seeds = opt.quick ? 1 : opt.seeds;
  res.rest_duration_s = opt.quick ? 20.0 : 60.0;
  res.trajectory_duration_s = opt.quick ? 20.0 : 60.0;
  res.scan_start_s = 2.0;
  res.scan_end_s = 4.0;
  // After the fused heading is acquired: its hypotheses are decided 12.6-19.3 s into the scan on
  // seeds 1-10 (the runs record when, DensityRun::heading_decided_s).
  res.late_scan_start_s = 22.0;
  res.late_scan_end_s = 24.0;
  res.stress_duration_s = opt.quick ? 35.0 : 60.0;
  res.mapping_model = opt.mapping_model;
  {
    Scenario lap = load_scenario(resolve_scenario(res.mapping_model.scenario));
    res.lap_s = scenario_path_end(lap, opt.first_seed);
  }
  std::mutex say_mutex;
  const Say say = [&](const std::string& m) {
    std::lock_guard<std::mutex> lock(say_mutex);
    if (progress) progress(m);
  };
  std::vector<Job> jobs;
  Outputs out;
  for (const std::string& g : opt.only) {
    if (!std::set<std::string>{"rest", "trajectory", "density", "stress", "mapping_time", "mapping_stress"}.count(g)) {
      throw Error(fmt::format(
          "paper experiment: no group of runs named '{}' (rest, trajectory, density, stress, mapping_time, mapping_stress)", g));
    }
  }
  const auto wanted = [&](const char* g) { return opt.only.empty() || opt.only.count(g) > 0; };
  if (wanted("rest")) add_rest_runs(opt, seeds, res, jobs);
  if (wanted("trajectory")) add_trajectory_runs(opt, seeds, res, out, jobs);
  if (wanted("density")) add_density_runs(opt, opt.quick ? 1 : std::max(seeds, opt.density_seeds), res, out, jobs);
  if (wanted("stress")) add_stress_runs(opt, seeds, res, jobs);
  if (wanted("mapping_time")) add_mapping_time_runs(opt, opt.quick ? 1 : std::max(seeds, 5), res, out, say, jobs);
  if (wanted("mapping_stress") && !opt.quick) add_mapping_stress_run(opt, res, say, jobs);
  const std::string scratch = (fs::path(opt.work_dir) / "dataset").string();
  run_jobs(jobs, opt.threads, scratch, say);
  fs::remove_all(scratch);
  merge(out, res);
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace fusionmap::experiment
