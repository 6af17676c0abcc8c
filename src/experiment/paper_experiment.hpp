#pragma once
// `fusionmap experiment paper`: the paper's experiments (Section III) on the simulated robot and
// room, each with two methods, over several seeds:
//  - base: visual odometry with the gyro prior at 1 Hz, the rate the paper's computer managed,
//    and the mapper at that rate;
//  - proposed: the EKF of IPS + wheels + IMU at 10 Hz, the mapper's rates synchronised to it.
// Experiments: 1 at rest (the paper's Fig. 2), 2 trajectory error at four speeds (Fig. 3),
// 3 map density on the 2 s scan (Fig. 4), with 3D views of the maps in the report. Experiment 4
// (mapping time, Fig. 5) is not here yet (issue 15).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "eval/stationary.hpp"
#include "io/trajectory.hpp"
#include "viewer/map_viewer.hpp"

namespace fusionmap::experiment {

struct PaperOptions {
  int seeds = 5;             ///< Seeds per experiment and setting: first_seed, first_seed + 1, ...
  uint64_t first_seed = 1;
  bool quick = false;        ///< 1 seed and short runs, for CI.
  int threads = 0;           ///< Rendering threads (0: every core).
  std::string work_dir;      ///< Where the datasets are rendered (each removed after its run).
  std::size_t view_points = 200000;  ///< Points per 3D view in the report (16 bytes each, base64).
};

/// Experiment 1: 60 s at rest.
struct RestRun {
  std::string method;
  uint64_t seed = 0;
  StationaryStats stats;
  std::vector<double> t;                   ///< For the plot (first seed only).
  std::vector<Eigen::Vector3d> error_m;
};

/// Experiment 2: one setting and seed.
struct TrajectoryRun {
  std::string setting;       ///< Scenario name.
  double v_mps = 0, w_radps = 0;
  uint64_t seed = 0;
  double base_ate_m = 0, proposed_ate_m = 0;          ///< Raw odometry, mean ATE.
  double base_map_ate_m = -1, proposed_map_ate_m = -1;  ///< The mapper's optimised trajectory (-1: not run).
  int base_losses = 0;       ///< Visual-odometry tracking losses.
  /// The base's visual odometry at the camera's full 30 Hz, which our VO keeps up with here: no
  /// handicapped baseline (first seed only; -1: not run).
  double base_30hz_ate_m = -1;
  int base_30hz_losses = 0;
  Trajectory gt, base, proposed;  ///< For the plots (first seed only; aligned as scored).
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
};

struct PaperResults {
  PaperOptions options;
  double rest_duration_s = 0, trajectory_duration_s = 0, scan_start_s = 0, scan_end_s = 0;
  std::vector<RestRun> rest;
  std::vector<TrajectoryRun> trajectory;
  std::vector<DensityRun> density;
  /// 3D views for the report: the scan's base and proposed maps and the fastest setting's
  /// proposed map (first seed), each decimated to PaperOptions::view_points.
  std::vector<viewer::MapView> views;
  double wall_s = 0;
};

/// Runs experiments 1-3. `progress(message)` is called as each run starts.
PaperResults run_paper_experiments(const PaperOptions& opt, const std::function<void(const std::string&)>& progress);

/// Writes results.json, results.md and report.html (plots as PNG, embedded) into out_dir.
/// `command`: the command line that reproduces the run.
void write_paper_report(const PaperResults& r, const std::string& out_dir, const std::string& command);

}  // namespace fusionmap::experiment
