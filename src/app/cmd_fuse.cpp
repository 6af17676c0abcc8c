#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>

#include "app/commands.hpp"
#include "fusion/runner.hpp"
#include "io/csv.hpp"
#include "io/trajectory_io.hpp"
#include "io/vo_file.hpp"

namespace fusionmap::app {

namespace {
std::string sibling(const std::string& out, const std::string& suffix) {
  std::filesystem::path p(out);
  return (p.parent_path() / (p.stem().string() + suffix)).string();
}
void report_heading(const fusion::FusionRun& run) {
  if (run.heading_hypotheses_left > 1) {
    spdlog::warn("  heading: {} hypotheses still alive at the end (the motion never told them apart); the output "
                 "is the leading one's, #{}", run.heading_hypotheses_left, run.heading_hypothesis);
  } else if (run.heading_decided_at > 0) {
    spdlog::info("  heading: hypothesis #{} won at t = {:.3f} s (0 = initial_state's yaw)", run.heading_hypothesis,
                 run.heading_decided_at);
  }
}

/// A sensor gated more than a few percent of the time has a noise model (its own, or the process
/// noise) that does not fit the data; without a gyro, the yaw rate's process noise is the usual one.
void warn_gated_share(const fusion::FusionRun& run) {
  constexpr double kShare = 0.05;
  for (const auto& s : run.stats) {
    const long n = s.accepted + s.rejected_gate;
    if (n < 20 || s.rejected_gate <= kShare * n) continue;
    std::string hint;
    if (s.name == "wheels" && !run.sensors.gyro) {
      hint = ": without a gyro the yaw rate has only the wheels to follow it, so its process noise "
             "(process_noise_covariance[5]) must allow the robot's real yaw accelerations (docs/fusion.md)";
    }
    spdlog::warn("  {} gated {} of {} measurements ({:.0f}%){}", s.name, s.rejected_gate, n,
                 100.0 * s.rejected_gate / n, hint);
  }
}

}  // namespace

bool report_health(const fusion::HealthReport& h) {
  constexpr std::size_t kShown = 20;
  for (std::size_t i = 0; i < h.events.size() && i < kShown; ++i) {
    const fusion::HealthEvent& e = h.events[i];
    spdlog::warn("  health: {} at t = {:.3f} s: {}", fusion::to_string(e.issue), e.t, e.detail);
  }
  if (h.events.size() > kShown) spdlog::warn("  health: {} more failures", h.events.size() - kShown);
  if (h.ok()) {
    spdlog::info("  health: every check passed");
    return true;
  }
  spdlog::warn("  health: {} failures, {} resets, {} outputs unhealthy", h.events.size(), h.resets,
               h.unhealthy_outputs);
  return false;
}


Runner add_fuse(CLI::App& app) {
  struct Opts {
    std::string dataset;
    std::string config;
    std::string out = "fused.tum";
    bool smooth = false;
    bool sorted = false;
    bool keep_going = false;
    std::string vo;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("dataset", o->dataset, "Dataset directory (see docs/dataset_format.md)")->required();
  app.add_option("--config", o->config, "Fusion configuration YAML (default: config/paper_robot.yaml)");
  app.add_option("--out", o->out, "Output TUM trajectory; the diagnostics CSV is written beside it")->capture_default_str();
  app.add_flag("--smooth", o->smooth, "Also write the RTS-smoothed trajectory (<out>.smoothed.tum) and its covariance (<out>.smoothed.csv)");
  app.add_option("--vo", o->vo, "Visual odometry to fuse as one more input (TUM, base_link poses); enables it");
  app.add_flag("--sorted", o->sorted,
               "Feed measurements by measurement time instead of arrival time (no late-arrival rollbacks)");
  app.add_flag("--keep-going", o->keep_going,
               "Exit 0 even when the health checks failed (the diagnostics CSV still marks unhealthy rows)");
  return [o]() {
    const std::string cfg_path = o->config.empty() ? fusion::builtin_config_path("paper_robot.yaml") : o->config;
    fusion::FusionConfig cfg = fusion::load_fusion_config(cfg_path);
    const bool ips_on = cfg.ips.enabled && cfg.ips.config[fusion::kRlX];
    DatasetReadOptions ro_data;
    ro_data.groundtruth = false;
    ro_data.ranges = ro_data.require_ranges = ips_on && cfg.ips.mode == "ranges";
    ro_data.ips = ips_on && cfg.ips.mode == "position";
    ro_data.wheels = cfg.wheels.enabled;
    ro_data.wheel_input = cfg.wheels.input == "speeds" ? WheelInput::kSpeeds
                          : cfg.wheels.input == "twist" ? WheelInput::kTwist
                                                        : WheelInput::kTicks;
    ro_data.imu = cfg.imu.enabled;
    ro_data.missing_hint = [&cfg_path](const std::string& sensor) {
      return fmt::format("{} enables this sensor: set {}.enabled: false there to fuse without it", cfg_path, sensor);
    };
    Dataset d = read_dataset(o->dataset, ro_data);
    if (!o->vo.empty()) {
      d.visual_odometry = read_trajectory(o->vo);
      d.visual_odometry_chain_starts = read_vo_chain_starts(o->vo);
      cfg.visual_odometry.enabled = true;
    }
    if (cfg.visual_odometry.enabled && d.visual_odometry.empty()) {
      spdlog::error("visual_odometry is enabled but {} has no vo.tum (pass --vo FILE)", o->dataset);
      return 2;
    }
    fusion::RunOptions ro;
    ro.smooth = o->smooth;
    ro.arrival_order = !o->sorted;
    ro.relative_motion = true;  // The CSV carries each step's relative-motion covariance, for the mapper.
    const fusion::FusionRun run = fusion::run_fusion(d, cfg, ro);
    if (!std::filesystem::path(o->out).parent_path().empty()) {
      std::filesystem::create_directories(std::filesystem::path(o->out).parent_path());
    }
    write_tum(o->out, fusion::to_trajectory(run.filtered));
    write_text_file(sibling(o->out, ".csv"), fusion::format_diagnostics(run.filtered));
    if (o->smooth) {
      write_tum(sibling(o->out, ".smoothed.tum"), fusion::to_trajectory(run.smoothed));
      write_text_file(sibling(o->out, ".smoothed.csv"), fusion::format_diagnostics(run.smoothed));
    }

    spdlog::info("fused {} measurements in {:.3f} s ({:.0f} per second) with {}", run.measurements, run.wall_time_s,
                 run.measurements / std::max(run.wall_time_s, 1e-9), cfg_path);
    for (const std::string& line : fusion::describe(run.sensors)) spdlog::info("  {}", line);
    spdlog::info("  {}", run.start);
    if (!run.range_mixture.empty()) spdlog::info("  {}", run.range_mixture);
    if (!run.range_scale_note.empty()) spdlog::info("  {}", run.range_scale_note);
    if (!run.process_noise_note.empty()) spdlog::info("  {}", run.process_noise_note);
    report_heading(run);
    // The mounting each fused sensor was taken into base_link with, and where it came from.
    const auto& mounts = run.preprocess.mounts;
    if (mounts.size() == 3) {
      if (run.sensors.absolute_position()) spdlog::info("  {}", mounts[0]);
      if (run.sensors.gyro || run.sensors.accel) spdlog::info("  {}", mounts[1]);
      if (run.sensors.ips_heading) spdlog::info("  {}", mounts[2]);
    }
    if (run.sensors.gyro || run.sensors.accel) spdlog::info("  IMU bias calibration: {}", run.preprocess.imu_calibration_note);
    if (run.preprocess.ips_invalid) spdlog::info("  skipped {} IPS fixes flagged invalid", run.preprocess.ips_invalid);
    if (run.preprocess.vo_chain_breaks) {
      spdlog::info("  VO: {} steps across a tracking loss not fused (the chain restarts after each loss)",
                   run.preprocess.vo_chain_breaks);
    }
    if (run.before_init) spdlog::info("  skipped {} measurements older than the initialisation", run.before_init);
    for (const auto& s : run.stats) {
      if (s.accepted + s.rejected_gate + s.rejected_other + s.too_old + s.duplicate + s.time_jump + s.bad_stamp == 0) {
        continue;
      }
      spdlog::info("  {:<10} accepted {:>7}  gated {:>5}  other {:>3}  too old {:>3}  duplicate {:>3}  replays {:>5}  "
                   "forced {:>3}  mean NIS/dof of accepted {:.2f}",
                   s.name, s.accepted, s.rejected_gate, s.rejected_other, s.too_old, s.duplicate, s.replays, s.forced,
                   s.nis_dof ? s.nis_sum / s.nis_dof : 0.0);
      if (s.time_jump + s.bad_stamp > 0) {
        spdlog::warn("  {:<10} refused {} stamps far ahead of the filter (max_time_jump) and {} non-finite stamps",
                     s.name, s.time_jump, s.bad_stamp);
      }
    }
    spdlog::info("wrote {} ({} poses at {} Hz) and {}", o->out, run.filtered.size(), cfg.frequency,
                 sibling(o->out, ".csv"));
    if (o->smooth) spdlog::info("wrote {} and {}", sibling(o->out, ".smoothed.tum"), sibling(o->out, ".smoothed.csv"));
    warn_gated_share(run);
    if (report_health(run.health)) return 0;
    if (o->keep_going) {
      spdlog::warn("the filter was not healthy (see above): exiting 0 because of --keep-going");
      return 0;
    }
    spdlog::error("the filter was not healthy (see above); the outputs are written, with healthy = 0 on the rows "
                  "concerned. Pass --keep-going to exit 0 anyway");
    return 3;
  };
}

}  // namespace fusionmap::app
