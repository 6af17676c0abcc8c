#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <memory>

#include "app/commands.hpp"
#include "sim/simulator.hpp"

namespace fusionmap::app {

Runner add_simulate(CLI::App& app) {
  struct Opts {
    std::string scenario;
    uint64_t seed = 1;
    std::string out;
    bool list = false;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("--scenario", o->scenario, "Built-in scenario name (see --list) or a scenario .yaml file");
  app.add_option("--seed", o->seed, "Random seed; the same seed gives byte-identical files")->capture_default_str();
  app.add_option("--out", o->out, "Output dataset directory");
  app.add_flag("--list", o->list, "List the built-in scenarios and exit");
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
    const Scenario sc = load_scenario(path);
    const auto t0 = std::chrono::steady_clock::now();
    const SimulationResult r = simulate(sc, o->seed);
    write_simulation(o->out, r, path, o->seed);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    spdlog::info("simulated '{}' ({:.0f} s, seed {}) in {:.2f} s -> {}", sc.name, sc.duration_s, o->seed, secs, o->out);
    spdlog::info("  IPS: {} fixes ({} invalid, {} with multipath), {} emissions dropped; wheels: {} samples; IMU: {} samples",
                 r.dataset.ips.size(), r.ips_invalid, r.ips_outliers, r.ips_dropped, r.dataset.wheels.size(),
                 r.dataset.imu.size());
    return 0;
  };
}

}  // namespace fusionmap::app
