#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <memory>

#include "app/commands.hpp"
#include "core/angles.hpp"
#include "fusion/bag_fusion.hpp"
#include "io/calibration.hpp"
#include "io/trajectory_io.hpp"

namespace fusionmap::app {

Runner add_fuse_bag(CLI::App& app) {
  struct Opts {
    std::string bag, config, calibration, out = "fused_bag.tum";
  };
  auto o = std::make_shared<Opts>();
  app.add_option("bag", o->bag, "ROS 1 bag (format 2.0; uncompressed, bz2 or lz4 chunks; indexed or not)")->required();
  app.add_option("--config", o->config, "Bag fusion configuration (e.g. config/robot_localization_test2.yaml)")->required();
  app.add_option("--calibration", o->calibration,
                 "calibration.yaml whose imu.T_base_imu places IMU sources that neither the config nor the bag's "
                 "/tf_static does");
  app.add_option("--out", o->out, "Output TUM trajectory")->capture_default_str();
  return [o]() {
    fusion::BagFusionConfig cfg = fusion::load_bag_fusion_config(o->config);
    if (!o->calibration.empty()) cfg.calibration_T_base_imu = read_calibration(o->calibration).T_base_imu;
    const Bag bag = read_bag(o->bag);
    if (bag.truncated_bytes > 0) {
      spdlog::warn("{}: the bag is cut short: its last {} bytes are not a whole record and were dropped", o->bag,
                   bag.truncated_bytes);
    }
    const fusion::BagFusionRun run = fusion::fuse_bag(bag, cfg);
    write_tum(o->out, run.filtered);
    const auto& x = run.final_state;
    spdlog::info("fused {} messages from {} ({} chunks); {} variances raised to 1e-9", run.messages, o->bag, bag.chunks,
                 run.covariance_repairs);
    if (run.ips_invalid > 0) spdlog::info("{} hedge_pos fixes flagged not valid were skipped", run.ips_invalid);
    if (run.ranges_out_of_limits > 0) {
      spdlog::info("{} Range readings outside [min_range, max_range] were skipped", run.ranges_out_of_limits);
    }
    if (run.absent_imu_parts > 0) {
      spdlog::info("{} IMU parts flagged absent (covariance[0] = -1) were not fused", run.absent_imu_parts);
    }
    for (const auto& e : run.extrinsics) {
      const Eigen::Vector3d rpy = rpy_from_quat(Eigen::Quaterniond(e.T_base_sensor.linear()));
      const Eigen::Vector3d t = e.T_base_sensor.translation();
      auto log = e.source == "identity (not found)" ? spdlog::level::warn : spdlog::level::info;
      spdlog::log(log, "  {} (frame '{}'): T_base_sensor xyz [{:.4f}, {:.4f}, {:.4f}] rpy [{:.4f}, {:.4f}, {:.4f}] from {}",
                  e.sensor, e.frame, t.x(), t.y(), t.z(), rpy.x(), rpy.y(), rpy.z(), e.source);
    }
    for (const auto& s : run.stats) {
      spdlog::info("  {:<36} accepted {:>6}  gated {:>4}  other {:>3}  too old {:>3}  duplicate {:>3}  time jump {:>3}",
                   s.name, s.accepted, s.rejected_gate, s.rejected_other, s.too_old, s.duplicate, s.time_jump);
    }
    spdlog::info("final position at t={:.3f} s: ({:.4f}, {:.4f}, {:.4f}); wrote {}", run.final_time, x[0], x[1], x[2],
                 o->out);
    return 0;
  };
}

}  // namespace fusionmap::app
