// libFuzzer target: the strict YAML reader through every configuration that uses it: the fusion
// config, the bag fusion config, calibration.yaml, scenarios, and fusionmap_node's
// robot_localization-named parameters (alone, and as a dump of several nodes). The first byte
// picks which.
#include "core/error.hpp"
#include "fusion/bag_fusion.hpp"
#include "fusion/config.hpp"
#include "fusion/rl_params.hpp"
#include "fuzz_util.hpp"
#include "io/calibration.hpp"
#include "sim/scenario.hpp"

using namespace fusionmap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string path = fuzz::write_scratch(data + 1, size - 1, ".yaml");
  try {
    switch (data[0] % 6) {
      case 0: (void)fusion::load_fusion_config(path); break;
      case 1: (void)fusion::load_bag_fusion_config(path); break;
      case 2: (void)read_calibration(path); break;
      case 3: (void)load_scenario(path); break;
      case 4: (void)fusion::read_rl_params_file(path); break;
      case 5: (void)fusion::read_rl_params_file(path, "/fusionmap_node"); break;
    }
  } catch (const Error&) {
  }
  return 0;
}
