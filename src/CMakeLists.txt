# One library per domain; the CLI in app/ is a thin layer over them. The libraries are STATIC
# whatever BUILD_SHARED_LIBS says: catkin (src/ros) turns that option on in the cache, which made
# every configure after the first rebuild everything as shared libraries.
find_package(Threads REQUIRED)
add_library(fusionmap_core STATIC
  core/angles.cpp
  core/error.cpp
  core/heap.cpp
  core/multilateration.cpp
  core/rng.cpp
  core/stamps.cpp
  core/parallel.cpp
  core/yaml_reader.cpp)
target_include_directories(fusionmap_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fusionmap_core PUBLIC Eigen3::Eigen yaml-cpp fmt::fmt PRIVATE Threads::Threads)
target_compile_definitions(fusionmap_core PUBLIC FUSIONMAP_SOURCE_DIR="${FUSIONMAP_SOURCE_DIR}")

add_library(fusionmap_io STATIC
  io/bag_rgbd.cpp
  io/calibration.cpp
  io/csv.cpp
  io/dataset.cpp
  io/ips_capture.cpp
  io/ips_packet_sink.cpp
  io/ips_raw.cpp
  io/ips_recorder.cpp
  io/librsf.cpp
  io/marvelmind.cpp
  io/marvelmind_dashboard.cpp
  io/png_writer.cpp
  io/rgbd.cpp
  io/ros_image.cpp
  io/rosbag.cpp
  io/rosbag_chunk.cpp
  io/rosbag_writer.cpp
  io/dataset_bag.cpp
  io/sensor_bag.cpp
  io/ros_msgs.cpp
  io/serial_port.cpp
  io/trajectory_io.cpp
  io/vo_file.cpp)
find_package(PNG REQUIRED)
target_link_libraries(fusionmap_io PUBLIC fusionmap_core ${OpenCV_LIBS} PRIVATE BZip2::BZip2 PkgConfig::LZ4 PNG::PNG)
target_include_directories(fusionmap_io SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

add_library(fusionmap_sim STATIC
  sim/camera_sim.cpp
  sim/camera_writer.cpp
  sim/imu_sim.cpp
  sim/ips_sim.cpp
  sim/motion_profile.cpp
  sim/map_truth.cpp
  sim/scene.cpp
  sim/scenario.cpp
  sim/simulator.cpp
  sim/texture.cpp
  sim/trajectory.cpp
  sim/wheel_sim.cpp)
target_link_libraries(fusionmap_sim PUBLIC fusionmap_io PRIVATE Threads::Threads)

add_library(fusionmap_eval STATIC
  eval/align.cpp
  eval/allan.cpp
  eval/associate.cpp
  eval/bootstrap.cpp
  eval/metrics.cpp
  eval/rpe.cpp
  eval/report.cpp
  eval/stationary.cpp)
target_link_libraries(fusionmap_eval PUBLIC fusionmap_io)

add_library(fusionmap_fusion STATIC
  fusion/bag_fusion.cpp
  fusion/bag_stream.cpp
  fusion/beacon_refinement.cpp
  fusion/bag_measurements.cpp
  fusion/config.cpp
  fusion/config_checks.cpp
  fusion/ekf.cpp
  fusion/extrinsics.cpp
  fusion/engine.cpp
  fusion/heading_hypotheses.cpp
  fusion/ips_calibration.cpp
  fusion/health.cpp
  fusion/live_fusion.cpp
  fusion/live_rl.cpp
  fusion/live_planar.cpp
  fusion/motion_model.cpp
  fusion/preprocess.cpp
  fusion/process_noise.cpp
  fusion/range_mixture.cpp
  fusion/range_scale.cpp
  fusion/runner.cpp
  fusion/planar_stream.cpp
  fusion/planar_inputs.cpp
  fusion/sensor_set.cpp
  fusion/simd_dispatch.cpp
  fusion/simd_kernels.cpp
  fusion/smoother.cpp
  fusion/start_fix.cpp
  fusion/relative_motion.cpp
  fusion/output_policy.cpp
  fusion/source_health.cpp
  fusion/rep105.cpp
  fusion/rl_keys.cpp
  fusion/rl_params.cpp
  fusion/stamp_dejitter.cpp
  fusion/yaw_acceleration.cpp
  fusion/wheel_odometry.cpp)
target_link_libraries(fusionmap_fusion PUBLIC fusionmap_io)
# The filter core is the longest file to compile (both motion models' fixed-size instances): on
# its own it compiles beside the other batches instead of lengthening one.
set_source_files_properties(fusion/ekf.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# The filter's inner kernels also get an AVX2 + FMA build, chosen at run time when the CPU has
# it (fusion/simd_kernels.hpp). Only that file is compiled for AVX2.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(fusion/simd_kernels.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  target_compile_definitions(fusionmap_fusion PRIVATE FUSIONMAP_AVX2_KERNELS)
endif()

add_library(fusionmap_vo STATIC
  vo/features.cpp
  vo/gyro_prior.cpp
  vo/pnp.cpp
  vo/rgbd_odometry.cpp
  vo/vo_options.cpp
  vo/vo_runner.cpp)
target_link_libraries(fusionmap_vo PUBLIC fusionmap_io)

add_library(fusionmap_mapping STATIC
  mapping/live_mapper.cpp
  mapping/mapper_node_params.cpp
  mapping/loop_closure.cpp
  mapping/map_database.cpp
  mapping/mapper.cpp
  mapping/mapper_memory.cpp
  mapping/mapper_localize.cpp
  mapping/mapper_options.cpp
  mapping/map_export.cpp
  mapping/node_selector.cpp
  mapping/occupancy_grid.cpp
  mapping/odometry_source.cpp
  mapping/ply.cpp
  mapping/point_cloud.cpp
  mapping/pose_graph.cpp
  mapping/rtabmap_params.cpp
  mapping/vocabulary.cpp)
target_link_libraries(fusionmap_mapping PUBLIC fusionmap_vo PRIVATE Ceres::ceres SQLite::SQLite3)

add_library(fusionmap_viewer STATIC viewer/map_viewer.cpp)
target_link_libraries(fusionmap_viewer PUBLIC fusionmap_mapping fusionmap_eval)

add_library(fusionmap_experiment STATIC
  experiment/experiment_common.cpp
  experiment/experiment_runs.cpp
  experiment/mapping_time.cpp
  experiment/mapping_time_report.cpp
  experiment/beyond_paper_report.cpp
  experiment/paper_report.cpp
  experiment/report_stats.cpp
  experiment/verdicts.cpp)
target_link_libraries(fusionmap_experiment PUBLIC fusionmap_sim fusionmap_eval fusionmap_fusion fusionmap_mapping fusionmap_viewer
                      PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(fusionmap_experiment PRIVATE FUSIONMAP_VERSION="${PROJECT_VERSION}")

add_executable(fusionmap
  app/main.cpp
  app/cmd_experiment.cpp
  app/cmd_view.cpp
  app/cmd_map.cpp
  app/cmd_simulate.cpp
  app/cmd_eval.cpp
  app/cmd_fuse.cpp
  app/cmd_fuse_bag.cpp
  app/cmd_node_params.cpp
  app/cmd_import.cpp
  app/cmd_calibrate.cpp
  app/cmd_ips.cpp
  app/cmd_rtabmap_params.cpp
  app/cmd_rgbd_preview.cpp
  app/cmd_vo.cpp
  app/cmd_bag.cpp)
target_link_libraries(fusionmap PRIVATE fusionmap_sim fusionmap_eval fusionmap_fusion fusionmap_vo fusionmap_mapping fusionmap_experiment CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)

if(FUSIONMAP_ROS)
  add_subdirectory(ros)
endif()
