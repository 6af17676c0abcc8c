// `calibrate-ips`: the IPS's range scale and beacon positions from a recording (fusion/ips_calibration.hpp), written
// into a copy of the dataset's calibration.yaml.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "fusion/ips_calibration.hpp"
#include "io/calibration.hpp"
#include "io/dataset.hpp"

namespace fusionmap::app {

Runner add_calibrate_ips(CLI::App& app) {
  struct Opts {
    std::string dataset, config, out;
    bool scale_only = false;
    int rounds = fusion::IpsCalibrationOptions{}.rounds;
    int passes = 4;  // Each pass takes about 2/3 of the scale error left (0.0027, 0.0008, 0.0003 on paper_v030_w078).
  };
  auto o = std::make_shared<Opts>();
  app.add_option("dataset", o->dataset, "Dataset directory with ips_ranges.csv (docs/dataset_format.md)")->required();
  app.add_option("--config", o->config, "Fusion configuration YAML (default: config/paper_robot.yaml); fused in ranges mode");
  app.add_option("--out", o->out, "calibration.yaml to write (default: DATASET/calibration_calibrated.yaml)");
  app.add_option("--passes", o->passes, "Fuse-and-solve passes")->capture_default_str()->check(CLI::Range(1, 10));
  app.add_option("--rounds", o->rounds, "Rounds of (scale, beacons), each fused with the last round's result")
      ->capture_default_str()
      ->check(CLI::Range(1, 5));
  app.add_flag("--scale-only", o->scale_only, "Leave the beacons at the survey (do not refine them)");
  return [o]() {
    const std::string cfg_path = o->config.empty() ? fusion::builtin_config_path("paper_robot.yaml") : o->config;
    fusion::FusionConfig cfg = fusion::load_fusion_config(cfg_path);
    if (cfg.ips.mode != "ranges") spdlog::info("{} fuses the IPS fixes: the calibration fuses its ranges instead", cfg_path);
    cfg.ips.mode = "ranges";
    cfg.finalize();
    DatasetReadOptions ro;
    ro.groundtruth = false;
    ro.ranges = ro.require_ranges = true;
    ro.ips = false;
    ro.wheels = cfg.wheels.enabled;
    ro.wheel_input = cfg.wheels.input == "speeds" ? WheelInput::kSpeeds
                     : cfg.wheels.input == "twist" ? WheelInput::kTwist
                                                   : WheelInput::kTicks;
    ro.imu = cfg.imu.enabled;
    const Dataset d = read_dataset(o->dataset, ro);
    fusion::IpsCalibrationOptions opt;
    opt.passes = o->passes;
    opt.rounds = o->rounds;
    opt.refine_beacons = !o->scale_only;
    const fusion::IpsCalibrationResult c = fusion::calibrate_ips(d, cfg, opt);
    for (std::size_t i = 0; i < c.passes.size(); ++i) {
      const auto& p = c.passes[i];
      spdlog::info("round {}, pass {}: range scale {:.6f}; RMS range residual {:.4f} -> {:.4f} m over {} ranges",
                   p.round + 1, i + 1, p.range_scale, p.rms_before_m, p.rms_after_m, p.ranges);
    }
    const double step = c.passes.size() > 1 ? c.range_scale - c.passes[c.passes.size() - 2].range_scale : 0.0;
    if (std::abs(step) > 1e-4) {
      spdlog::warn("the scale still moved by {:.6f} in the last pass: run more --passes", step);
    }
    if (c.refinement) {
      const auto& r = *c.refinement;
      spdlog::info("beacons refined (round {}) over {} trajectory segments: RMS range residual {:.4f} -> {:.4f} m over {} ranges",
                   c.passes.back().round + 1, r.segments, r.rms_before_m, r.rms_after_m, r.ranges);
      for (std::size_t i = 0; i < r.beacons.size(); ++i) {
        const Eigen::Vector3d dp = r.beacons[i].p_in_map - d.calibration.beacons[i].p_in_map;
        spdlog::info("  beacon {}: moved [{:+.4f}, {:+.4f}, {:+.4f}] m from the survey", r.beacons[i].address, dp.x(),
                     dp.y(), dp.z());
      }
    }
    Calibration out = d.calibration;
    out.ips_range_scale = c.range_scale;
    out.beacons = c.beacons;
    const std::string path =
        o->out.empty() ? (std::filesystem::path(o->dataset) / "calibration_calibrated.yaml").string() : o->out;
    write_calibration(path, out);
    spdlog::info("ranges read {:.4f} % long; wrote {} (ips.range_scale {:.6f}{}). Use it as the dataset's "
                 "calibration.yaml to fuse with it, in ranges mode.",
                 100.0 * (c.range_scale - 1.0), path, c.range_scale, c.refinement ? ", refined beacons" : "");
    return 0;
  };
}

}  // namespace fusionmap::app
