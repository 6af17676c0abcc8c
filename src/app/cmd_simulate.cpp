#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <memory>

#include "app/commands.hpp"
#include "sim/camera_writer.hpp"
#include "sim/simulator.hpp"

namespace fusionmap::app {

Runner add_simulate(CLI::App& app) {
  struct Opts {
    std::string scenario;
    uint64_t seed = 1;
    std::string out;
    bool list = false;
    bool camera = false;
    double camera_rate = 0.0;
    double duration = 0.0;
    int threads = 0;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("--scenario", o->scenario, "Built-in scenario name (see --list) or a scenario .yaml file");
  app.add_option("--seed", o->seed, "Random seed; the same seed gives byte-identical files")->capture_default_str();
  app.add_option("--out", o->out, "Output dataset directory");
  app.add_flag("--list", o->list, "List the built-in scenarios and exit");
  app.add_flag("--camera", o->camera, "Render the RGB-D camera too (rgb/, depth/, rgb.txt, depth.txt)");
  app.add_option("--camera-rate", o->camera_rate, "Camera frame rate, Hz (overrides the scenario's sensors.camera.rate_hz)");
  app.add_option("--duration", o->duration, "Shorten the run to this many seconds (overrides duration_s)");
  app.add_option("--threads", o->threads, "Rendering threads (0: every core); the files do not depend on it")
      ->capture_default_str();
  return [o]() {
    if (o->list) {
      for (const auto& name : list_scenarios()) {
        const Scenario s = load_scenario(resolve_scenario(name));
        fmt::print("{:<22} {:>6.0f} s  {}\n", name, s.duration_s, s.description);
      }
      return 0;
    }
    if (o->scenario.empty() || o->out.empty()) {
      spdlog::error("simulate needs --scenario and --out (or --list)");
      return 2;
    }
    const std::string path = resolve_scenario(o->scenario);
    Scenario sc = load_scenario(path);
    if (o->camera) sc.camera.enabled = true;
    if (o->camera_rate > 0) sc.camera.rate_hz = o->camera_rate;
    if (o->duration > 0) sc.duration_s = o->duration;
    if (o->camera_rate > 0 || o->duration > 0) sc.validate(path);
    const auto t0 = std::chrono::steady_clock::now();
    const SimulationResult r = simulate(sc, o->seed);
    write_simulation(o->out, r, path, o->seed);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    spdlog::info("simulated '{}' ({:.0f} s, seed {}) in {:.2f} s -> {}", sc.name, sc.duration_s, o->seed, secs, o->out);
    spdlog::info("  IPS: {} fixes ({} invalid, {} with multipath), {} emissions dropped; wheels: {} samples; IMU: {} samples",
                 r.dataset.ips.size(), r.ips_invalid, r.ips_outliers, r.ips_dropped, r.dataset.wheels.size(),
                 r.dataset.imu.size());
    if (sc.camera.enabled) {
      const auto t1 = std::chrono::steady_clock::now();
      const CameraWriteStats cs = write_camera_stream(sc, o->seed, o->out, o->threads, [](int done, int total) {
        if (done % 300 == 0 || done == total) spdlog::info("  camera: {}/{} frames", done, total);
      });
      const double cam_secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
      spdlog::info("  camera: {} RGB-D frames at {:.0f} Hz in {:.1f} s ({:.1f} frames/s), {:.1f} % of pixels with depth",
                   cs.frames, sc.camera.rate_hz, cam_secs, cs.frames / cam_secs, 100.0 * cs.valid_depth_fraction);
    }
    return 0;
  };
}

}  // namespace fusionmap::app
