// fusionmap: indoor mapping with IPS + wheel + IMU fusion. A thin CLI over the libraries.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <map>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "core/heap.hpp"

int main(int argc, char** argv) {
  // The camera and the visual odometry allocate and free image buffers of a few MB per frame:
  // kept in the heap, `experiment paper --quick` took 10 % less time with 14x fewer page faults.
  const bool heap_set = fusionmap::keep_large_buffers_in_heap();
  CLI::App app{
      "fusionmap: fast, accurate indoor 3D mapping with multi-sensor fusion.\n"
      "Simulate the paper's robot (with a rendered RGB-D camera), fuse IPS + wheel encoders + IMU with an EKF,\n"
      "run RGB-D visual odometry (the paper's base method), and evaluate trajectories."};
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "Print debug messages");

  std::map<CLI::App*, fusionmap::app::Runner> runners;
  auto add = [&](const char* name, const char* help, auto adder) {
    CLI::App* sub = app.add_subcommand(name, help);
    runners[sub] = adder(*sub);
  };
  add("simulate", "Simulate a scenario: the robot, its IPS, wheel encoders, IMU and (--camera) RGB-D camera, as a dataset",
      fusionmap::app::add_simulate);
  add("fuse", "Fuse a dataset's IPS, wheel and IMU data with the EKF into filtered odometry (TUM + CSV)",
      fusionmap::app::add_fuse);
  add("fuse-bag", "Fuse a ROS 1 bag's odometry and IMU topics with the 3D filter (robot_localization-style)",
      fusionmap::app::add_fuse_bag);
  add("import-rsf", "Import a libRSF text recording (UWB ranges, wheel speeds, ground truth) as a dataset directory",
      fusionmap::app::add_import_rsf);
  add("calibrate-ips", "Estimate the IPS's range scale (speed of sound) from a recording, in ranges mode",
      fusionmap::app::add_calibrate_ips);
  add("node-params", "Check fusionmap_node's robot_localization-named parameters and print the filter they configure",
      fusionmap::app::add_node_params);
  add("eval", "Evaluate estimated trajectories against ground truth (ATE, alignment, report)",
      fusionmap::app::add_eval);
  add("vo", "RGB-D visual odometry (ORB + PnP RANSAC, gyro rotation prior): the paper's base method",
      fusionmap::app::add_vo);
  add("map", "RGB-D mapping over a dataset's images and an odometry trajectory: nodes at the detection rate, "
      "cloud (PLY) and occupancy grid", fusionmap::app::add_map);
  add("experiment", "Run the paper's experiments on the simulated robot and room (report.html, results.json)",
      fusionmap::app::add_experiment);
  add("view", "Write an interactive 3D view of a map (cloud, trajectory, grid) as one HTML file", fusionmap::app::add_view);
  add("ips", "Marvelmind IPS input: record a live serial stream, decode a capture or dashboard log into ips.csv",
      fusionmap::app::add_ips);
  add("rtabmap-params", "Write rtabmap_ros parameters synchronised with the fused odometry's rate (for the real RTAB-Map)",
      fusionmap::app::add_rtabmap_params);
  add("bag-info", "List a ROS 1 bag's topics, types, counts and rates (read as a stream: any size)",
      fusionmap::app::add_bag_info);
  add("dataset-to-bag", "Write a dataset's RGB-D frames as a ROS 1 bag (Image, CameraInfo, /tf_static)",
      fusionmap::app::add_dataset_to_bag);
  add("sensors-to-bag", "Write a dataset's wheels, IMU and IPS fixes as a ROS 1 bag (Odometry, Imu, hedge_pos_a)",
      fusionmap::app::add_sensors_to_bag);
  add("map-info", "Print a map database's node, link and loop counts, extent and integrity", fusionmap::app::add_map_info);
  add("map-export", "Write a map database's cloud (PLY, filters as asked), occupancy grid and trajectory, from the database alone",
      fusionmap::app::add_map_export);
  add("map-reprocess", "Map a map database's stored nodes again with other mapper options, into a new database",
      fusionmap::app::add_map_reprocess);
  add("rgbd-preview", "Write a contact sheet of an RGB-D sequence: colour beside colour-mapped depth",
      fusionmap::app::add_rgbd_preview);

  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(verbose ? spdlog::level::debug : spdlog::level::info);
  spdlog::set_pattern("[%l] %v");
  if (!heap_set) spdlog::debug("the heap keeps no large buffers for reuse (core/heap.hpp: not glibc, or it refused)");
  try {
    for (auto& [sub, run] : runners) {
      if (sub->parsed()) return run();
    }
  } catch (const fusionmap::Error& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("internal error: {}", e.what());
    return 3;
  }
  return 1;
}
