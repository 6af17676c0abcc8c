#pragma once
// Helpers of the engine tests: the engine's options and a sorted paper measurement stream.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "fusion/engine.hpp"
#include "fusion/preprocess.hpp"
#include "fusion_test_util.hpp"

namespace fusionmap::test {

/// The planar engine's options with the paper sensors' gates and `history` seconds of history.
inline fusion::EngineOptions engine_options(double history = 1.0) {
  fusion::EngineOptions o;
  o.history_length_s = history;
  o.sensor_names = fusion::kPlanarSensorNames;
  o.rejection_threshold = {4.0, 6.0, 8.0, 8.0};
  return o;
}

/// The measurements of a paper_v030_w078 run with `seed`, in processing order.
inline std::vector<fusion::Measurement> paper_measurements(uint64_t seed) {
  const SimulationResult sim = simulate(builtin("paper_v030_w078"), seed);
  fusion::FusionConfig cfg = fusion::default_fusion_config();
  cfg.finalize();
  fusion::PreprocessReport rep;
  std::vector<fusion::Measurement> ms = fusion::make_measurements(sim.dataset, cfg, rep);
  std::stable_sort(ms.begin(), ms.end(), fusion::process_before);
  return ms;
}

}  // namespace fusionmap::test
