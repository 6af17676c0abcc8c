find_package(GTest REQUIRED)
find_package(PNG REQUIRED)
include(GoogleTest)

# Real reference data the tests read, carried in the repository (tests/data, each with LICENSE and README).
set(FUSIONMAP_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

# fusionmap_test(NAME [COST N] SOURCES...): COST makes the executable's tests start first under
# `ctest -j` when the run has no timings of its own yet (a fresh clone), so that the slowest do
# not end the run alone.
function(fusionmap_test name)
  cmake_parse_arguments(T "" "COST" "" ${ARGN})
  if(NOT T_COST)
    set(T_COST 0)
  endif()
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE fusionmap_sim fusionmap_eval fusionmap_fusion GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE FUSIONMAP_TEST_DATA_DIR="${FUSIONMAP_TEST_DATA_DIR}"
                                             FUSIONMAP_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/test-cache")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 COST ${T_COST})
endfunction()

fusionmap_test(test_core core/test_angles.cpp core/test_heap.cpp core/test_parallel.cpp core/test_rng.cpp core/test_yaml_reader.cpp)
fusionmap_test(test_io io/test_csv.cpp io/test_trajectory_io.cpp io/test_dataset.cpp io/test_rgbd.cpp io/test_marvelmind.cpp
               io/test_ips_capture.cpp io/test_ips_raw.cpp io/test_serial_port.cpp io/test_rosbag_write.cpp io/test_rosbag_hostile.cpp
               io/test_bag_rgbd.cpp io/test_librsf.cpp)
# The serial test drives a pseudo-terminal (openpty, in libutil) and runs the fusionmap binary.
target_link_libraries(test_io PRIVATE util)
add_dependencies(test_io fusionmap)
fusionmap_test(test_sim sim/test_motion.cpp sim/test_ips.cpp sim/test_wheels.cpp sim/test_imu.cpp sim/test_simulator.cpp sim/test_camera.cpp sim/test_camera_effects.cpp sim/test_map_truth.cpp)
fusionmap_test(test_eval eval/test_align.cpp eval/test_bootstrap.cpp eval/test_metrics.cpp eval/test_relative.cpp)
fusionmap_test(test_report eval/test_report.cpp)
target_link_libraries(test_report PRIVATE PNG::PNG)
fusionmap_test(test_fusion_models fusion/test_jacobians.cpp fusion/test_ekf.cpp fusion/test_ekf_robustness.cpp fusion/test_rl_reference.cpp)
# The longest test file to compile: on its own, beside the other batches (unity builds).
set_source_files_properties(fusion/test_ekf.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# The speed benchmark's robot_localization reference is checked against our filter.
target_include_directories(test_fusion_models PRIVATE ${FUSIONMAP_SOURCE_DIR}/bench)
fusionmap_test(test_fusion_engine fusion/test_engine.cpp fusion/test_engine_edges.cpp fusion/test_config.cpp)
fusionmap_test(test_fusion_accuracy fusion/test_accuracy.cpp fusion/test_health.cpp fusion/test_ips_calibration.cpp fusion/test_range_scale.cpp fusion/test_real_uwb.cpp fusion/test_smoothing_bound.cpp fusion/test_heading.cpp fusion/test_paired_heading.cpp fusion/test_sensor_subsets.cpp fusion/test_stamp_dejitter.cpp
               fusion/test_yaw_acceleration.cpp fusion/test_planar_stream.cpp fusion/test_planar_inputs.cpp)
fusionmap_test(test_fusion_consistency fusion/test_consistency.cpp fusion/test_smoother.cpp)
fusionmap_test(test_fusion_bag fusion/test_rl_bag.cpp fusion/test_bag_extrinsics.cpp fusion/test_bag_sources.cpp
               fusion/test_bag_stream.cpp fusion/test_rl_params.cpp fusion/test_rl_migration.cpp fusion/test_rep105.cpp
               fusion/test_sensor_bag.cpp fusion/test_live_fusion.cpp fusion/test_live_planar.cpp)
fusionmap_test(test_vo COST 100 vo/test_vo_real.cpp vo/test_vo_sim.cpp)
target_link_libraries(test_vo PRIVATE fusionmap_vo)
fusionmap_test(test_mapping COST 50 mapping/test_mapping_parts.cpp mapping/test_mapping_runs.cpp mapping/test_pose_graph.cpp mapping/test_mapping_loop.cpp mapping/test_mapping_db.cpp mapping/test_mapping_scan.cpp mapping/test_rtabmap_params.cpp mapping/test_live_mapper.cpp)
target_link_libraries(test_mapping PRIVATE fusionmap_mapping fusionmap_vo SQLite::SQLite3)
# The crash test runs the fusionmap binary and kills it.
add_dependencies(test_mapping fusionmap)
fusionmap_test(test_experiment COST 1000 experiment/test_paper_experiment.cpp experiment/test_verdicts.cpp experiment/test_mapping_time.cpp)
target_link_libraries(test_experiment PRIVATE fusionmap_experiment nlohmann_json::nlohmann_json)
fusionmap_test(test_viewer viewer/test_map_viewer.cpp)
target_link_libraries(test_viewer PRIVATE fusionmap_viewer)

# The ROS node's integration test (-DFUSIONMAP_ROS=ON): rosmaster, fusionmap_node, rosbag play of
# fuse's exit codes and health lines, on a locked-out run and on the real UWB recording.
add_test(NAME Cli.FuseExitsNonZeroWhenUnhealthy
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/fuse_health.sh $<TARGET_FILE:fusionmap> ${FUSIONMAP_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/fuse_health)
set_tests_properties(Cli.FuseExitsNonZeroWhenUnhealthy PROPERTIES TIMEOUT 120)
# calibrate-ips on a simulated recording, then fuse with what it wrote.
add_test(NAME Cli.CalibrateIpsWritesACalibrationThatLowersTheError
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/calibrate_ips.sh $<TARGET_FILE:fusionmap> ${FUSIONMAP_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/calibrate_ips)
set_tests_properties(Cli.CalibrateIpsWritesACalibrationThatLowersTheError PROPERTIES TIMEOUT 120)
# robot_localization users' files through fuse-bag and node-params.
add_test(NAME Cli.FuseBagTakesRobotLocalizationFiles
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/fuse_bag_migration.sh $<TARGET_FILE:fusionmap> ${FUSIONMAP_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/fuse_bag_migration)
set_tests_properties(Cli.FuseBagTakesRobotLocalizationFiles PROPERTIES TIMEOUT 120)
# REP-105 through the CLI: a simulated run as the robot's bag, fused with the paper node's parameters.
add_test(NAME Cli.FuseBagWritesBothRep105Frames
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/fuse_bag_rep105.sh $<TARGET_FILE:fusionmap> ${FUSIONMAP_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/fuse_bag_rep105)
set_tests_properties(Cli.FuseBagWritesBothRep105Frames PROPERTIES TIMEOUT 120)

# test2.bag, rosbag record, then check_node_output against fuse-bag.
if(FUSIONMAP_ROS)
  add_executable(check_node_output ros/check_node_output.cpp)
  target_link_libraries(check_node_output PRIVATE fusionmap_fusion GTest::gtest)
  add_test(NAME RosNode.PlaysTest2IntoTheNodeAndMatchesFuseBag
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros/node_integration.sh $<TARGET_FILE:fusionmap_node>
                   $<TARGET_FILE:check_node_output> ${FUSIONMAP_SOURCE_DIR}/config/fusionmap_node_test2.yaml
                   ${FUSIONMAP_TEST_DATA_DIR}/robot_localization/test2.bag ${CMAKE_CURRENT_BINARY_DIR}/ros_node_integration)
  set_tests_properties(RosNode.PlaysTest2IntoTheNodeAndMatchesFuseBag PROPERTIES TIMEOUT 300 COST 100)
  add_executable(decoy_hedgehog ros/decoy_hedgehog.cpp)
  target_link_libraries(decoy_hedgehog PRIVATE fusionmap_io)
  add_test(NAME RosNode.Rep105FramesFromTheRobotsBag
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros/node_rep105.sh $<TARGET_FILE:fusionmap_node>
                   $<TARGET_FILE:check_node_output> $<TARGET_FILE:fusionmap> $<TARGET_FILE:decoy_hedgehog>
                   $<TARGET_FILE:set_pose_client>
                   ${FUSIONMAP_SOURCE_DIR}/config/fusionmap_node_paper.yaml ${CMAKE_CURRENT_BINARY_DIR}/ros_node_rep105)
  set_tests_properties(RosNode.Rep105FramesFromTheRobotsBag PROPERTIES TIMEOUT 300 COST 100)
  add_test(NAME RosNode.TwoNodesAsRobotLocalizationsSetup
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros/node_two_nodes.sh $<TARGET_FILE:fusionmap_node>
                   $<TARGET_FILE:check_node_output> $<TARGET_FILE:fusionmap> $<TARGET_FILE:decoy_hedgehog>
                   ${FUSIONMAP_SOURCE_DIR}/config/fusionmap_node_paper.yaml ${CMAKE_CURRENT_BINARY_DIR}/ros_node_two_nodes)
  set_tests_properties(RosNode.TwoNodesAsRobotLocalizationsSetup PROPERTIES TIMEOUT 300 COST 100)
  find_package(roscpp REQUIRED)
  add_executable(set_pose_client ros/set_pose_client.cpp)
  target_include_directories(set_pose_client SYSTEM PRIVATE ${roscpp_INCLUDE_DIRS})
  target_include_directories(set_pose_client PRIVATE ${FUSIONMAP_SOURCE_DIR}/src)
  target_link_libraries(set_pose_client PRIVATE ${roscpp_LIBRARIES})
  set_target_properties(set_pose_client PROPERTIES CXX_STANDARD 17)
  add_executable(check_planar_output ros/check_planar_output.cpp)
  target_link_libraries(check_planar_output PRIVATE fusionmap_fusion)
  add_test(NAME RosNode.PlanarEngineLiveIsFuseSorted
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros/node_planar.sh $<TARGET_FILE:fusionmap_node>
                   $<TARGET_FILE:check_planar_output> $<TARGET_FILE:fusionmap>
                   ${FUSIONMAP_SOURCE_DIR}/config/fusionmap_node_planar.yaml ${FUSIONMAP_SOURCE_DIR}/config/paper_robot.yaml
                   ${CMAKE_CURRENT_BINARY_DIR}/ros_node_planar)
  set_tests_properties(RosNode.PlanarEngineLiveIsFuseSorted PROPERTIES TIMEOUT 300 COST 100)
  add_executable(check_mapper_output ros/check_mapper_output.cpp)
  target_link_libraries(check_mapper_output PRIVATE fusionmap_mapping)
  find_package(std_srvs REQUIRED)
  add_executable(mapper_service_client ros/mapper_service_client.cpp)
  target_include_directories(mapper_service_client SYSTEM PRIVATE ${roscpp_INCLUDE_DIRS} ${std_srvs_INCLUDE_DIRS})
  target_link_libraries(mapper_service_client PRIVATE ${roscpp_LIBRARIES})
  set_target_properties(mapper_service_client PROPERTIES CXX_STANDARD 17)
  add_test(NAME RosNode.MapperNodeBesideTheLocalizationNodeMakesTheMapOfFusionmapMap
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros/node_mapper.sh $<TARGET_FILE:fusionmap_node>
                   $<TARGET_FILE:fusionmap_mapper_node> $<TARGET_FILE:check_mapper_output> $<TARGET_FILE:fusionmap>
                   $<TARGET_FILE:mapper_service_client>
                   ${FUSIONMAP_SOURCE_DIR}/config/fusionmap_node_planar.yaml ${FUSIONMAP_SOURCE_DIR}/config/fusionmap_mapper_node.yaml
                   ${FUSIONMAP_SOURCE_DIR}/config/paper_robot.yaml ${CMAKE_CURRENT_BINARY_DIR}/ros_node_mapper)
  set_tests_properties(RosNode.MapperNodeBesideTheLocalizationNodeMakesTheMapOfFusionmapMap PROPERTIES TIMEOUT 400 COST 100)
endif()
if(FUSIONMAP_ROS)
  # The real-time ROS tests share this lock; the test that loads every core takes it alone.
  set_tests_properties(RosNode.PlaysTest2IntoTheNodeAndMatchesFuseBag RosNode.Rep105FramesFromTheRobotsBag
                       RosNode.TwoNodesAsRobotLocalizationsSetup RosNode.PlanarEngineLiveIsFuseSorted
                       RosNode.MapperNodeBesideTheLocalizationNodeMakesTheMapOfFusionmapMap
                       PROPERTIES ENVIRONMENT FUSIONMAP_MACHINE_LOCK=${CMAKE_BINARY_DIR}/test-cache/machine.lock)
  add_test(NAME LaunchFiles.ParseAndConfigureTheNode
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros/launch_files.sh $<TARGET_FILE:fusionmap> ${FUSIONMAP_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/launch_files)
  set_tests_properties(LaunchFiles.ParseAndConfigureTheNode PROPERTIES TIMEOUT 120)
endif()
