find_package(GTest REQUIRED)
include(GoogleTest)

# Tests may read the shared reference data beside the repository (../shared/data).
get_filename_component(FUSIONMAP_SHARED_DIR "${FUSIONMAP_SOURCE_DIR}/../shared" ABSOLUTE)

function(fusionmap_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE fusionmap_sim fusionmap_eval fusionmap_fusion GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE FUSIONMAP_SHARED_DIR="${FUSIONMAP_SHARED_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

fusionmap_test(test_core core/test_angles.cpp core/test_rng.cpp core/test_yaml_reader.cpp)
fusionmap_test(test_io io/test_csv.cpp io/test_trajectory_io.cpp io/test_dataset.cpp)
fusionmap_test(test_sim sim/test_motion.cpp sim/test_ips.cpp sim/test_wheels.cpp sim/test_imu.cpp sim/test_simulator.cpp)
fusionmap_test(test_eval eval/test_align.cpp eval/test_metrics.cpp eval/test_relative.cpp)
fusionmap_test(test_fusion_models fusion/test_jacobians.cpp fusion/test_ekf.cpp)
fusionmap_test(test_fusion_engine fusion/test_engine.cpp fusion/test_config.cpp)
fusionmap_test(test_fusion_accuracy fusion/test_accuracy.cpp)
fusionmap_test(test_fusion_consistency fusion/test_consistency.cpp)
fusionmap_test(test_fusion_bag fusion/test_rl_bag.cpp)
