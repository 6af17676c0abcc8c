// libFuzzer target: a libRSF recording (ranges with anchors per line, wheel speeds) imported and
// fused with config/uwb_wheels.yaml, the path a user's raw UWB recording takes. Bad lines are
// ParseErrors (expected); a recording that imports must fuse without any other exception, and the
// health report must hold: when it says healthy, every output is finite and within the physical
// limits and the covariance bound the checks enforce. A diverged run that passes for healthy is a
// finding (`fuse` would exit 0 on it).
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/error.hpp"
#include "fusion/config.hpp"
#include "fusion/runner.hpp"
#include "fuzz_util.hpp"
#include "io/librsf.hpp"

using namespace fusionmap;

namespace {
[[noreturn]] void broken(const char* what) {
  std::fprintf(stderr, "fuzz_fuse: invariant broken: %s\n", what);
  std::abort();
}

const fusion::FusionConfig& config() {
  static const fusion::FusionConfig cfg = [] {
    fusion::FusionConfig c = fusion::load_fusion_config(fusion::builtin_config_path("uwb_wheels.yaml"));
    c.ips.mixture.min_samples = 20;  // Refits within the short inputs a fuzzer makes.
    c.ips.mixture.refit_every = 10;
    c.finalize();
    return c;
  }();
  return cfg;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_scratch(data, size, ".txt");
  Dataset d;
  try {
    const RsfRecording rec = read_librsf(path);
    d = librsf_to_dataset(rec, std::nullopt, path).dataset;
  } catch (const Error&) {
    return 0;  // A bad line: a named error, as expected.
  }
  const fusion::FusionConfig& cfg = config();
  fusion::FusionRun run;
  try {
    run = fusion::run_fusion(d, cfg);
  } catch (const Error&) {
    return 0;  // Nothing to start from, no measurement: named errors.
  }
  if (!run.health.ok()) return 0;  // Said so: fuse exits 3.
  using S = fusion::PlanarState;
  for (const fusion::FusedSample& f : run.filtered) {
    if (!f.healthy) broken("a row marked unhealthy in a healthy run");
    if (!f.x.allFinite() || !f.P.allFinite()) broken("non-finite output in a healthy run");
    if (std::hypot(f.x[S::kVx], f.x[S::kVy]) > cfg.health.max_speed_mps) broken("speed beyond the limit, healthy");
    if (std::abs(f.x[S::kVyaw]) > cfg.health.max_yaw_rate_radps) broken("yaw rate beyond the limit, healthy");
    if (run.sensors.absolute_position() &&
        std::sqrt(std::max(f.P(S::kX, S::kX), f.P(S::kY, S::kY))) > cfg.health.max_position_std_m) {
      broken("position std beyond the bound, healthy");
    }
  }
  return 0;
}
