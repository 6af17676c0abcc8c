#include "fusion/ips_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "fusion/preprocess.hpp"
#include "fusion/runner.hpp"

namespace fusionmap::fusion {

namespace {

/// One range, as measured (before any scale), and the distance the smoothed trajectory gives.
struct RangeObs {
  double measured = 0.0;
  double distance = 0.0;
};

std::vector<RangeObs> observations(const Dataset& d, const FusionConfig& cfg, const FusionRun& run) {
  PreprocessReport rep;
  std::vector<RangeObs> out;
  for (const SmoothedRange& r : smoothed_ranges(d, make_measurements(d, cfg, rep), run)) {
    out.push_back({r.r * d.calibration.ips_range_scale, (r.p_hedge - d.calibration.beacons[r.beacon].p_in_map).norm()});
  }
  return out;
}

/// Gauss-Newton for the scale against fixed distances: measured = scale x distance.
void solve(const std::vector<RangeObs>& obs, const IpsCalibrationOptions& opt, double noise_m, double& scale,
           IpsCalibrationPass& pass) {
  auto rms = [&] {
    double sum = 0.0;
    for (const RangeObs& o : obs) sum += (scale * o.distance - o.measured) * (scale * o.distance - o.measured);
    return std::sqrt(sum / static_cast<double>(obs.size()));
  };
  pass.rms_before_m = rms();
  const double huber = opt.huber_sigmas * noise_m, cut = opt.cut_sigmas * noise_m;
  const double w_prior = 1.0 / (opt.scale_prior_std * opt.scale_prior_std);
  for (int it = 0; it < opt.iterations; ++it) {
    double a = w_prior, g = w_prior * (scale - 1.0);
    for (const RangeObs& o : obs) {
      const double e = scale * o.distance - o.measured;
      // Multipath only lengthens ranges: a one-sided tail that Huber weights would still pull
      // the scale up with. Beyond the cut a range counts not at all.
      if (std::abs(e) > cut) continue;
      const double w = (std::abs(e) <= huber ? 1.0 : huber / std::abs(e)) / (noise_m * noise_m);
      a += w * o.distance * o.distance;
      g += w * o.distance * e;
    }
    const double step = -g / a;
    scale += step;
    if (std::abs(step) < 1e-12) break;
  }
  pass.rms_after_m = rms();
  pass.range_scale = scale;
  pass.ranges = static_cast<long>(obs.size());
}

}  // namespace

void IpsCalibrationOptions::validate() const {
  if (passes < 1) throw Error("IPS calibration: passes must be at least 1");
  if (rounds < 1) throw Error("IPS calibration: rounds must be at least 1");
  if (iterations < 1) throw Error("IPS calibration: iterations must be at least 1");
  if (!(scale_prior_std > 0.0) || !(huber_sigmas > 0.0) || !(cut_sigmas > 0.0))
    throw Error("IPS calibration: scale_prior_std, huber_sigmas and cut_sigmas must be positive");
}

IpsCalibrationResult calibrate_ips(const Dataset& d, const FusionConfig& given, const IpsCalibrationOptions& opt) {
  opt.validate();
  FusionConfig cfg = given;
  if (cfg.ips.mode != "ranges" || !cfg.ips.enabled) throw Error("IPS calibration: needs ips.mode: ranges");
  if (d.calibration.beacons.empty()) throw Error("IPS calibration: calibration.yaml lists no beacon to range to");
  cfg.frequency = 0.0;  // An output at every measurement: the smoothed state at each range's own time.
  cfg.finalize();
  RunOptions ro;
  ro.smooth = true;
  ro.arrival_order = false;  // Time order: each output is at its measurement's time.
  IpsCalibrationResult res;
  double scale = d.calibration.ips_range_scale;
  res.beacons = d.calibration.beacons;
  Dataset pass_data = d;
  for (int round = 0; round < opt.rounds; ++round) {
    pass_data.calibration.beacons = res.beacons;
    // The scale has converged after the first round's passes; later rounds correct it once.
    for (int p = 0; p < (round == 0 ? opt.passes : 1); ++p) {
      pass_data.calibration.ips_range_scale = scale;
      const FusionRun run = run_fusion(pass_data, cfg, ro);
      const std::vector<RangeObs> obs = observations(pass_data, cfg, run);
      constexpr std::size_t kMinRanges = 50;
      if (obs.size() < kMinRanges) throw Error("IPS calibration: fewer than 50 ranges to the beacons after the start");
      IpsCalibrationPass pass;
      pass.round = round;
      solve(obs, opt, cfg.ips.range_noise_m, scale, pass);
      res.passes.push_back(pass);
    }
    if (!opt.refine_beacons) break;
    pass_data.calibration.ips_range_scale = scale;
    const FusionRun run = run_fusion(pass_data, cfg, ro);
    PreprocessReport rep;
    // The survey stays the prior and the gauge in every round; only the trajectory improves.
    res.refinement = refine_beacons(pass_data, make_measurements(pass_data, cfg, rep), run, cfg.ips.range_noise_m,
                                    d.calibration.beacons, opt.beacons);
    res.beacons = res.refinement->beacons;
  }
  res.range_scale = scale;
  return res;
}

Dataset apply_ips_calibration(Dataset d, const IpsCalibrationResult& c) {
  // Ranges that named a beacon by its surveyed position (preprocess looks them up by address) follow it.
  d.calibration.ips_range_scale = c.range_scale;
  d.calibration.beacons = c.beacons;
  return d;
}

}  // namespace fusionmap::fusion
