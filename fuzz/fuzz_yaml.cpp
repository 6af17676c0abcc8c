// libFuzzer target: the strict YAML reader through every configuration that uses it: the fusion
// config, the bag fusion config, calibration.yaml and scenarios. The first byte picks which.
#include "core/error.hpp"
#include "fusion/bag_fusion.hpp"
#include "fusion/config.hpp"
#include "fuzz_util.hpp"
#include "io/calibration.hpp"
#include "sim/scenario.hpp"

using namespace fusionmap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string path = fuzz::write_scratch(data + 1, size - 1, ".yaml");
  try {
    switch (data[0] % 4) {
      case 0: (void)fusion::load_fusion_config(path); break;
      case 1: (void)fusion::load_bag_fusion_config(path); break;
      case 2: (void)read_calibration(path); break;
      case 3: (void)load_scenario(path); break;
    }
  } catch (const Error&) {
  }
  return 0;
}
