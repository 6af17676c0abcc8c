// fusionmap vo: RGB-D visual odometry (the paper's base method) over a dataset's images.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "vo/vo_runner.hpp"

namespace fusionmap::app {

namespace fs = std::filesystem;

Runner add_vo(CLI::App& app) {
  struct Opts {
    std::string dataset;
    std::string out;
    std::string config;
    double max_rate = -1.0;
    bool no_gyro = false;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("DATASET", o->dataset, "Directory with an RGB-D sequence (TUM layout or Open3D's rgbd.match)")
      ->required();
  app.add_option("--out", o->out, "Output TUM trajectory (base_link in odom); a per-frame CSV is written beside it")
      ->required();
  app.add_option("--config", o->config, "VO options (config/visual_odometry.yaml documents every key)");
  app.add_option("--max-rate", o->max_rate, "Process at most this many frames per second of data (the paper's computer: about 1)");
  app.add_flag("--no-gyro", o->no_gyro, "Do not use the IMU gyro as a rotation prior");
  return [o]() {
    VoOptions opt = o->config.empty() ? VoOptions{} : load_vo_options(o->config);
    if (o->max_rate >= 0) opt.max_rate_hz = o->max_rate;
    if (o->no_gyro) opt.use_gyro_prior = false;
    opt.validate("command line");
    const fs::path dir(o->dataset);
    const RgbdSequence seq = read_rgbd_sequence(o->dataset);
    Calibration calib;
    if (fs::exists(dir / "calibration.yaml")) {
      calib = read_calibration((dir / "calibration.yaml").string());
    } else {
      spdlog::warn("{}: no calibration.yaml; poses are of the camera (T_base_camera = identity)", o->dataset);
    }
    std::vector<ImuSample> imu;
    if (fs::exists(dir / "imu.csv")) imu = read_imu((dir / "imu.csv").string());
    if (opt.use_gyro_prior && imu.empty()) spdlog::warn("{}: no imu.csv; running without the gyro rotation prior", o->dataset);
    const VoRun run = run_vo(seq, calib, imu, opt, [](int done, int total) {
      if (done % 300 == 0 || done == total) spdlog::info("  vo: {}/{} frames", done, total);
    });
    write_vo(o->out, run);
    int tracked = 0;
    double inliers = 0;
    for (const VoStep& s : run.steps) {
      if (s.status == VoStatus::kTracked) {
        ++tracked;
        inliers += s.inliers;
      }
    }
    const int processed = static_cast<int>(run.steps.size());
    spdlog::info("vo: {} frames, {} processed ({} skipped for --max-rate, {} unreadable), {} tracked, {} tracking losses, {} lost before the first pose, {} keyframes",
                 run.frames, processed, run.skipped_for_rate, run.bad_frames, tracked, run.losses, run.lost_before_init,
                 run.keyframes);
    spdlog::info("vo: mean inliers {:.0f}; gyro prior {}; {:.1f} ms per frame tracking ({:.0f} fps), {:.1f} ms decoding",
                 tracked ? inliers / tracked : 0.0, run.gyro_prior ? "on" : "off",
                 processed ? 1e3 * run.track_seconds / processed : 0.0,
                 run.track_seconds > 0 ? processed / run.track_seconds : 0.0,
                 processed ? 1e3 * run.load_seconds / processed : 0.0);
    for (const std::string& r : run.bad_frame_reasons) spdlog::warn("  skipped: {}", r);
    spdlog::info("wrote {} and {}", o->out, fs::path(o->out).replace_extension(".csv").string());
    return 0;
  };
}

}  // namespace fusionmap::app
