#pragma once
// `fusionmap experiment paper`: the paper's experiments (Section III) on the simulated robot and
// room, each with two methods, over several seeds:
//  - base: visual odometry with the gyro prior at 1 Hz, the rate the paper's computer managed,
//    and the mapper at that rate;
//  - proposed: the EKF of IPS + wheels + IMU at 10 Hz, the mapper's rates synchronised to it.
// Experiments: 1 at rest (the paper's Fig. 2), 2 trajectory error at four speeds (Fig. 3),
// 3 map density on the 2 s scan (Fig. 4), with 3D views of the maps in the report, 4 mapping time
// with an operator who intervenes when odometry is lost (Fig. 5).
#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "eval/stationary.hpp"
#include "fusion/runner.hpp"
#include "io/trajectory.hpp"
#include "mapping/point_cloud.hpp"
#include "sim/trajectory.hpp"
#include "viewer/map_viewer.hpp"

namespace fusionmap::experiment {

/// Experiment 4's operator and "done" (docs/experiments.md). The robot drives the mapping lap,
/// up to max_laps times. Whenever the method's odometry is lost, the operator stops the robot at
/// the end of its current move (every segment of the path is a rest-to-rest move), backs it up,
/// waits until the odometry has re-localised, drives the backed-up distance again and goes on.
/// Each intervention is simulated: the run is simulated again with it in the path.
struct InterventionModel {
  std::string scenario = "mapping";  ///< The mapping lap (scenarios/mapping.yaml).
  int max_laps = 2;                  ///< The lap is driven at most this many times.
  double backup_m = 0.3;             ///< How far the operator backs the robot up, m.
  double min_wait_s = 2.0;           ///< The shortest wait at rest after backing up, s.
  double wait_step_s = 1.0;          ///< The wait grows by this while the odometry has not re-localised, s ...
  double max_wait_s = 6.0;           ///< ... up to this; then the robot goes on regardless, s.
  int relocalised_samples = 2;       ///< Re-localised: the wait's last this-many odometry samples are not lost.
  int max_interventions = 40;        ///< After this many, losses are ignored (the run is flagged).
  /// After this many interventions in a row whose wait ended without re-localising, the operator
  /// gives up: the run ends there, not complete (0: never).
  int max_failed_waits = 3;
  /// The fused odometry counts as lost when its position std (sqrt of the x and y variances'
  /// sum) is over this (an IPS gap alone is not a loss: wheels and IMU carry on). The VO is lost
  /// when a frame fails to register. Before the first good sample nothing counts as lost.
  double proposed_lost_std_m = 0.10;
  double coverage = 0.95;            ///< Done: the map covers this share of the reachable surface.
  /// The surface is counted in cells of this size; a map point covers the cell of the true
  /// surface nearest to it when it is within this distance of it, m.
  double cell_m = 0.05;
  /// Simulated at first; extended by extend_laps while the data is not complete (the operator
  /// sees every surface in the map; they cannot see the map's error).
  double horizon_laps = 1.0;
  double extend_laps = 0.5;
};

/// Odometry samples, lost or not (as experiment 4's operator sees them), in time order.
struct OdometryStatus {
  std::vector<double> t;
  std::vector<bool> ok;
};

/// The fused odometry's status: lost while its position std (sqrt of the x and y variances' sum)
/// is over lost_std_m (InterventionModel::proposed_lost_std_m).
OdometryStatus fused_status(const fusion::FusionRun& f, double lost_std_m);

struct PaperOptions {
  int seeds = 5;             ///< Seeds per experiment and setting: first_seed, first_seed + 1, ...
  /// Seeds of experiment 3, which is cheap: enough to see the spread over seeds (1 with quick).
  int density_seeds = 10;
  uint64_t first_seed = 1;
  bool quick = false;        ///< 1 seed and short runs, for CI.
  int threads = 0;           ///< Runs at once, each rendering on one thread (1: one run at a time, rendering on one thread; 0: every core).
  std::string work_dir;      ///< Where the datasets are rendered (each removed after its run).
  std::size_t view_points = 200000;  ///< Points per 3D view in the report (16 bytes each, base64).
  InterventionModel mapping_model;   ///< Experiment 4 (5 seeds at least, as the paper's 5 runs; 1 with quick).
  /// Run only these groups of runs ("rest", "trajectory", "density", "stress", "mapping_time",
  /// "mapping_stress"),
  /// e.g. to check a part on its own; empty: all. write_paper_report needs all of them.
  std::set<std::string> only;
};

/// Experiment 1's third method: the base with a real camera's effects on (gain steps, flicker,
/// correlated depth error; sim/camera_sim.hpp), to measure what they do to the VO at rest.
inline const std::string kBaseCameraEffects = "base_camera_effects";

/// Experiment 1: 60 s at rest.
struct RestRun {
  std::string method;  ///< "base", "proposed" or kBaseCameraEffects.
  uint64_t seed = 0;
  StationaryStats stats;
  std::vector<double> t;                   ///< For the plot (first seed only).
  std::vector<Eigen::Vector3d> error_m;
  Trajectory gt, est;  ///< As scored (matched ground truth, the estimate), written to DIR/runs/.
};

/// Experiment 2: one setting and seed.
struct TrajectoryRun {
  std::string setting;       ///< Scenario name.
  double v_mps = 0, w_radps = 0;
  uint64_t seed = 0;
  double base_ate_m = 0, proposed_ate_m = 0;          ///< Raw odometry, mean ATE.
  double base_map_ate_m = -1, proposed_map_ate_m = -1;  ///< The mapper's optimised trajectory (-1: not run).
  /// The same odometry's ATE after an SE(3) alignment to the truth (evo's `-a`), which takes out
  /// a constant offset of the start (the base starts at the true pose, the proposed in the map frame).
  /// -1 where the run's path is a straight line, about which the rotation is undetermined.
  double base_ate_se3_m = -1, proposed_ate_se3_m = -1;
  /// The paper's metric: "the ground truth taken from the 3D map after the mapping process was
  /// completed", i.e. each method's odometry against its own mapper's final optimised node poses,
  /// at the nodes (no alignment; -1: the mapper did not run). A mapper that never corrects its
  /// odometry scores 0 here, however far off it is: the metric measures the map's corrections,
  /// not the truth.
  double base_vs_own_map_m = -1, proposed_vs_own_map_m = -1;
  Trajectory base_map_odometry, proposed_map_odometry;  ///< The odometry at the mappers' nodes, as scored.
  Trajectory base_map, proposed_map;                    ///< The mappers' optimised node poses (empty: not run).
  int base_losses = 0;       ///< Visual-odometry tracking losses.
  /// The base's visual odometry at the camera's full 30 Hz, which our VO keeps up with here: no
  /// handicapped baseline (-1: not run). Its trajectory as scored; its mapper at 1 Hz (the base's
  /// map-update rate): the optimised trajectory's ATE, the paper's metric, the node poses.
  double base_30hz_ate_m = -1;
  int base_30hz_losses = 0;
  Trajectory base_30hz;
  double base_30hz_map_ate_m = -1, base_30hz_vs_own_map_m = -1;
  Trajectory base_30hz_map, base_30hz_map_odometry;
  /// Beyond the paper, on the same run: the proposed EKF's offline RTS smoother, and the EKF
  /// fusing the raw beacon ranges (tightly coupled) instead of the device's position fixes.
  double proposed_smoothed_ate_m = 0, proposed_ranges_ate_m = 0;
  Trajectory gt, base, proposed;  ///< As scored (matched ground truth; no alignment), for the plots and DIR/runs/.
};

/// Experiment 2's base at the camera's full 30 Hz, on one setting and seed (merged into its
/// TrajectoryRun).
struct FullRateRun {
  double ate_m = -1;  ///< Mean ATE (-1: not run).
  int losses = 0;     ///< Visual-odometry tracking losses.
  Trajectory base;    ///< As scored.
  double map_ate_m = -1, vs_own_map_m = -1;  ///< Its mapper at 1 Hz: optimised ATE, the paper's metric.
  Trajectory map, map_odometry;              ///< The mapper's optimised node poses; the odometry there.
};

/// Beyond the paper: IPS trouble. The fast setting with a scripted 10 s IPS outage, and the same
/// with heavy multipath and dropouts as well; one seed.
struct StressRun {
  std::string name;        ///< "ips_outage" or "ips_outage_heavy".
  std::string description;
  uint64_t seed = 0;
  double base_ate_m = 0, proposed_ate_m = 0, proposed_smoothed_ate_m = 0, proposed_ranges_ate_m = 0;
  int ips_dropped = 0, ips_outliers = 0, ips_emissions = 0;
};

/// Experiment 3: the scan, one seed.
struct DensityMethod {
  std::size_t nodes = 0;
  long raw_points = 0, points = 0, covered_cells = 0;
  double mean_m = 0, p95_m = 0;
};
struct DensityRun {
  uint64_t seed = 0;
  DensityMethod base, proposed, proposed_no_thresholds;
  /// The base with the update thresholds off too: at its 1 Hz it still makes few nodes.
  DensityMethod base_no_thresholds;
  /// The same scan over a second window, after the fused heading has been acquired (the first
  /// is the first motion after power-on).
  DensityMethod late_base, late_proposed;
  double heading_decided_s = -1;  ///< When the fused run's heading hypotheses were decided (-1: never).
  /// The assembled clouds scored, written to DIR/runs/ (cloud.ply as `fusionmap map` writes it).
  mapping::Cloud base_cloud, proposed_cloud, proposed_no_thresholds_cloud;
};

struct Intervention {
  double t_lost_s = 0;    ///< The first lost odometry sample.
  double t_stop_s = 0;    ///< The end of the move it happened in: the robot is at rest.
  double wait_s = 0;      ///< How long it waited for the odometry, after backing up.
  double resume_s = 0;    ///< When it was back where it stopped, driving on.
  bool relocalised = true;  ///< False: the wait reached max_wait_s without re-localising.
};

/// Experiment 4's control: the base's 1 Hz camera and mapper with the true trajectory as its
/// odometry (never lost, no error): what the base's sampling alone allows.
inline const std::string kTruth1Hz = "truth_1hz";
/// Experiment 4's base with a VO that stays lost until a frame registers with its last keyframe
/// again (VoOptions::reset_when_lost false, as RTAB-Map's default Odom/ResetCountdown 0).
inline const std::string kBaseStaysLost = "base_stays_lost";

/// The mapping lap with the IPS out from 12 s to 57 s (scenarios/mapping_ips_outage.yaml).
inline const std::string kMappingOutageScenario = "mapping_ips_outage";

struct MappingTimeRun {
  std::string method;  ///< "proposed", "base", kTruth1Hz or kBaseStaysLost.
  uint64_t seed = 0;
  std::vector<Intervention> interventions;
  /// Map complete: the map's points, at the mapper's optimised poses, reached the coverage
  /// within the simulated time (a point off the true surface by more than cell_m covers nothing).
  bool done = false;
  double mapping_time_s = 0;  ///< When (the node that reached it); the simulated time if never.
  double final_coverage = 0;  ///< Share of the reachable surface covered at the end.
  /// Data complete: the same nodes' clouds at their true poses reached the coverage: the operator
  /// has driven enough and the mapper has taken enough frames, however wrong their poses.
  bool data_done = false;
  double data_time_s = 0;
  double final_data_coverage = 0;
  long reachable_cells = 0;   ///< Cells seen along the first lap from the true poses.
  double simulated_s = 0;     ///< The run's length, interventions included.
  /// The end of the first lap with the interventions made during it (the timing variant of one
  /// lap plus interventions), s.
  double one_lap_end_s = 0;
  bool gave_up = false;  ///< The operator gave up (InterventionModel::max_failed_waits).
  int passes = 0;             ///< Simulations run: one, plus one per intervention or longer wait or extension.
  std::size_t nodes = 0;
  std::vector<PathSegment> plan;  ///< The path driven: the laps with the interventions in them.
  std::vector<std::pair<double, double>> coverage_curve;       ///< (t s, share) at each node, optimised poses.
  std::vector<std::pair<double, double>> data_coverage_curve;  ///< The same at the true poses.
  /// When the data first covered 50, 80 and 90 % (-1: never): a finite comparison where a run
  /// never completes.
  std::vector<std::pair<double, double>> data_time_to;
};

struct PaperResults {
  PaperOptions options;
  double rest_duration_s = 0, trajectory_duration_s = 0, scan_start_s = 0, scan_end_s = 0;
  double late_scan_start_s = 0, late_scan_end_s = 0;  ///< Experiment 3's second window.
  std::vector<RestRun> rest;
  std::vector<TrajectoryRun> trajectory;
  std::vector<DensityRun> density;
  double stress_duration_s = 0;
  std::vector<StressRun> stress;
  InterventionModel mapping_model;
  double lap_s = 0;                          ///< One mapping lap (seed 1's start turn included), s.
  std::vector<MappingTimeRun> mapping_time;  ///< Per seed: proposed, base, truth at 1 Hz, base staying lost.
  /// Experiment 4's stress run: the proposed on the lap with a 45 s IPS outage
  /// (kMappingOutageScenario), the first seed; empty with quick.
  std::vector<MappingTimeRun> mapping_stress;
  /// 3D views for the report: the scan's base and proposed maps and the fastest setting's
  /// proposed map (first seed), each decimated to PaperOptions::view_points.
  std::vector<viewer::MapView> views;
  double wall_s = 0;
};

/// Runs experiments 1-4. `progress(message)` is called as each run starts.
PaperResults run_paper_experiments(const PaperOptions& opt, const std::function<void(const std::string&)>& progress);

/// Experiment 4 for one seed: the proposed method (whose first pass also gives the reachable
/// surface), the base, the base's sampling with the true odometry (kTruth1Hz) and the base with a
/// VO that stays lost (kBaseStaysLost). `work` is a scratch directory, removed afterwards.
std::vector<MappingTimeRun> mapping_time_runs(uint64_t seed, const InterventionModel& model, const std::string& work,
                                              int threads, const std::function<void(const std::string&)>& progress);

/// One method's run of experiment 4 ("proposed", "base", kTruth1Hz, kBaseStaysLost) on model.scenario. The
/// reachable surface's cells are computed on the first pass when `reachable` is empty.
MappingTimeRun mapping_run(const std::string& method, uint64_t seed, const InterventionModel& model, const std::string& dir,
                           int threads, std::vector<std::uint64_t>& reachable,
                           const std::function<void(const std::string&)>& say);

/// Writes results.json, results.md and report.html (plots as PNG, embedded) into out_dir, and in
/// out_dir/runs/ what the figures were computed from: every trajectory scored (TUM) and every
/// density cloud (PLY), so that they can be recomputed (docs/experiments.md).
/// `command`: the command line that reproduces the run.
void write_paper_report(const PaperResults& r, const std::string& out_dir, const std::string& command);

}  // namespace fusionmap::experiment
