#pragma once
// Subcommands of the fusionmap CLI. Each registers its options on the app and returns the
// function that runs it; the functions return the process exit code.
#include <CLI/CLI.hpp>
#include <functional>

#include "fusion/health.hpp"

namespace fusionmap::app {

using Runner = std::function<int()>;

/// Peak resident memory of this process, MB (VmHWM), or -1 where /proc does not say.
double peak_rss_mb();

/// Prints a run's health failures (fusion/health.hpp); returns whether it was healthy throughout.
bool report_health(const fusion::HealthReport& h);

Runner add_simulate(CLI::App& app);
Runner add_fuse(CLI::App& app);
Runner add_eval(CLI::App& app);
Runner add_fuse_bag(CLI::App& app);
Runner add_import_rsf(CLI::App& app);
Runner add_calibrate_ips(CLI::App& app);
Runner add_node_params(CLI::App& app);
Runner add_rgbd_preview(CLI::App& app);
Runner add_vo(CLI::App& app);
Runner add_map(CLI::App& app);
Runner add_map_info(CLI::App& app);
Runner add_map_export(CLI::App& app);
Runner add_map_reprocess(CLI::App& app);
Runner add_experiment(CLI::App& app);
Runner add_view(CLI::App& app);
Runner add_ips(CLI::App& app);
Runner add_rtabmap_params(CLI::App& app);
Runner add_bag_info(CLI::App& app);
Runner add_dataset_to_bag(CLI::App& app);
Runner add_sensors_to_bag(CLI::App& app);

}  // namespace fusionmap::app
