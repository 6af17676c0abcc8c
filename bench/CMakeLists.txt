# Speed figures are measured here, with Google Benchmark, not asserted by timed unit tests.
# Run: ./build/bin/fusionmap_bench  (add --benchmark_filter=NAME to pick one)
add_executable(fusionmap_bench bench_sim.cpp bench_camera.cpp bench_vo.cpp bench_fusion.cpp bench_smoother.cpp bench_eval.cpp bench_io.cpp bench_mapping.cpp)
target_link_libraries(fusionmap_bench PRIVATE fusionmap_sim fusionmap_eval fusionmap_fusion fusionmap_vo fusionmap_mapping benchmark::benchmark_main)
# OpenCV contrib's rgbd module, only for the benchmark that compares its RgbdOdometry with ours.
find_package(OpenCV 4 REQUIRED COMPONENTS rgbd)
target_link_libraries(fusionmap_bench PRIVATE opencv_rgbd)
