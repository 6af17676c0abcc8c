# libFuzzer targets (FUSIONMAP_FUZZ=ON, clang): see scripts/fuzz.sh.
function(fusionmap_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

fusionmap_fuzzer(fuzz_marvelmind fusionmap_io)
# The bag target fuzzes the reader, the decoders, the source converters and the engine, from seed
# bags that make_bag_seeds writes with the bag writer.
add_library(fusionmap_bag_seeds STATIC bag_seeds.cpp)
target_link_libraries(fusionmap_bag_seeds PUBLIC fusionmap_fusion)
target_include_directories(fusionmap_bag_seeds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
add_executable(make_bag_seeds make_bag_seeds.cpp)
target_link_libraries(make_bag_seeds PRIVATE fusionmap_bag_seeds)
fusionmap_fuzzer(fuzz_bag fusionmap_bag_seeds)
fusionmap_fuzzer(fuzz_csv fusionmap_io)
fusionmap_fuzzer(fuzz_yaml fusionmap_fusion fusionmap_sim)
# A libRSF recording imported and fused: the health report must not call a diverged run healthy.
fusionmap_fuzzer(fuzz_fuse fusionmap_fusion)
