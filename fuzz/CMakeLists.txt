# libFuzzer targets (FUSIONMAP_FUZZ=ON, clang): see scripts/fuzz.sh.
function(fusionmap_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

fusionmap_fuzzer(fuzz_marvelmind fusionmap_io)
fusionmap_fuzzer(fuzz_bag fusionmap_io)
fusionmap_fuzzer(fuzz_csv fusionmap_io)
fusionmap_fuzzer(fuzz_yaml fusionmap_fusion fusionmap_sim)
