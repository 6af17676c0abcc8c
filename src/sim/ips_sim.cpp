#include "sim/ips_sim.hpp"

#include <algorithm>
#include <cmath>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "core/multilateration.hpp"
#include "sim/pose_helpers.hpp"

namespace fusionmap {

void IpsSimOptions::validate(const std::string& where) const {
  auto need = [&](bool ok, const char* key, const char* why) {
    if (!ok) throw ConfigError(where, std::string("sensors.ips.") + key, why);
  };
  need(rate_hz > 0 && rate_hz <= 45, "rate_hz", "must be in (0, 45] (the device's range)");
  need(period_jitter_s >= 0 && period_jitter_s < 0.5 / rate_hz, "period_jitter_s", "must be >= 0 and < half a period");
  need(latency_min_s >= 0 && latency_min_s <= latency_max_s, "latency_min_s", "must be >= 0 and <= latency_max_s");
  need(latency_mean_s >= latency_min_s && latency_mean_s <= latency_max_s, "latency_mean_s",
       "must lie within [latency_min_s, latency_max_s]");
  need(latency_std_s >= 0, "latency_std_s", "must be >= 0");
  need(host_delay_min_s >= 0 && host_delay_min_s <= host_delay_max_s, "host_delay_min_s",
       "must be >= 0 and <= host_delay_max_s");
  need(host_delay_mean_s >= host_delay_min_s && host_delay_mean_s <= host_delay_max_s, "host_delay_mean_s",
       "must lie within [host_delay_min_s, host_delay_max_s]");
  need(host_delay_std_s >= 0, "host_delay_std_s", "must be >= 0");
  need(range_noise_m >= 0, "range_noise_m", "must be >= 0");
  need(std::abs(temperature_rate_c_per_s) < 0.1, "temperature_rate_c_per_s", "must be in (-0.1, 0.1) deg C/s");
  need(beacon_scale_error_min >= 0 && beacon_scale_error_min <= beacon_scale_error_max && beacon_scale_error_max < 0.5,
       "beacon_scale_error_min", "must satisfy 0 <= min <= max < 0.5");
  need(beacon_survey_std_m >= 0 && beacon_survey_std_m < 1, "beacon_survey_std_m", "must be in [0, 1) m");
  need(beacon_miss_prob >= 0 && beacon_miss_prob <= 1, "beacon_miss_prob", "must be a probability");
  need(dropout_prob >= 0 && dropout_prob <= 1, "dropout_prob", "must be a probability");
  need(dropout_mean_length >= 1, "dropout_mean_length", "must be >= 1");
  need(outlier_prob >= 0 && outlier_prob <= 1, "outlier_prob", "must be a probability");
  need(outlier_min_m >= 0 && outlier_min_m <= outlier_max_m, "outlier_min_m", "must be >= 0 and <= outlier_max_m");
  for (const auto& o : outages) need(o.first <= o.second, "outages", "each window must be [start, end] with start <= end");
  need(std::abs(range_bias_m) < 2, "range_bias_m", "must be in (-2, 2) m");
  need(nlos_prob >= 0 && nlos_prob <= 1, "nlos_prob", "must be a probability");
  need(nlos_excess_mean_m > 0 && nlos_excess_mean_m < 5, "nlos_excess_mean_m", "must be in (0, 5) m");
  need(!(round_robin && paired_heading), "round_robin", "gives no fix, so no paired heading: turn one off");
  need(paired_baseline_m > 0.02 && paired_baseline_m < 5, "paired_baseline_m", "must be in (0.02, 5) m");
  need(paired_position_noise_m >= 0 && paired_position_noise_m < 1, "paired_position_noise_m", "must be in [0, 1) m");
}

std::vector<IpsHeading> simulate_paired_heading(const IpsSimOptions& opt, const Calibration& calib, const GroundTruth& gt,
                                                const std::vector<IpsFix>& fixes, const std::vector<IpsTruth>& truth,
                                                Rng& rng) {
  std::vector<IpsHeading> out;
  const double deci_deg = 0.1 * kPi / 180.0;
  for (std::size_t i = 0; i < fixes.size() && i < truth.size(); ++i) {
    if (!fixes[i].valid()) continue;
    const double axis = gt.at(truth[i].t_emit).yaw + calib.paired_axis_yaw_in_base_rad;
    // The pair's axis vector plus each hedgehog's own error; one of them may suffer multipath.
    Eigen::Vector2d e1(rng.normal(0.0, opt.paired_position_noise_m), rng.normal(0.0, opt.paired_position_noise_m));
    Eigen::Vector2d e2(rng.normal(0.0, opt.paired_position_noise_m), rng.normal(0.0, opt.paired_position_noise_m));
    if (rng.bernoulli(opt.outlier_prob)) {
      const double dir = rng.uniform(-kPi, kPi), excess = rng.uniform(opt.outlier_min_m, opt.outlier_max_m);
      (rng.bernoulli(0.5) ? e1 : e2) += excess * Eigen::Vector2d(std::cos(dir), std::sin(dir));
    }
    const Eigen::Vector2d v = opt.paired_baseline_m * Eigen::Vector2d(std::cos(axis), std::sin(axis)) + e2 - e1;
    // The wire carries 0..359.9 deg in 0.1 deg steps.
    double a = std::atan2(v.y(), v.x());
    if (a < 0) a += 2.0 * kPi;
    a = std::round(a / deci_deg) * deci_deg;
    if (a >= 2.0 * kPi - 0.5 * deci_deg) a = 0.0;
    out.push_back({fixes[i].t, a, fixes[i].time_since_emission_s, fixes[i].address});
  }
  return out;
}

namespace {
bool in_outage(const IpsSimOptions& opt, double t) {
  return std::any_of(opt.outages.begin(), opt.outages.end(),
                     [t](const auto& o) { return t >= o.first && t <= o.second; });
}
}  // namespace

std::vector<Beacon> surveyed_beacons(const IpsSimOptions& opt, const std::vector<Beacon>& truth, Rng& rng) {
  std::vector<Beacon> out = truth;
  for (Beacon& b : out) {
    const Eigen::Vector3d e(rng.normal(), rng.normal(), rng.normal());
    b.p_in_map += e * opt.beacon_survey_std_m;
  }
  return out;
}

IpsSimOutput simulate_ips(const IpsSimOptions& opt, const Calibration& calib, const std::vector<Beacon>& true_beacons,
                          const GroundTruth& gt, Rng& rng) {
  IpsSimOutput out;
  const std::size_t nb = calib.beacons.size();
  if (true_beacons.size() != nb) throw Error("IPS simulation: the true and surveyed beacon lists differ in length");
  std::vector<Eigen::Vector3d> used_pos;
  std::vector<double> used_range;
  Eigen::Vector3d last_fix = Eigen::Vector3d::Zero();
  for (const auto& b : calib.beacons) last_fix += b.p_in_map / static_cast<double>(std::max<std::size_t>(nb, 1));
  last_fix.z() = 0.0;  // Start the solver below the beacons.
  // Each beacon's systematic distance error; the common temperature error multiplies it at each emission.
  std::vector<double> scale(nb);
  for (std::size_t i = 0; i < nb; ++i) {
    const double frac = rng.uniform(opt.beacon_scale_error_min, opt.beacon_scale_error_max);
    const double sign = rng.bernoulli(0.5) ? 1.0 : -1.0;
    scale[i] = 1.0 + sign * frac;
  }
  int burst_left = 0;
  double prev_rx = -1e300;
  std::size_t turn = 0;  // round_robin: the anchor this emission ranges.

  for (double t_emit = 1.0 / opt.rate_hz; t_emit <= gt.duration();
       t_emit += 1.0 / opt.rate_hz + rng.normal(0.0, opt.period_jitter_s)) {
    ++out.emissions;
    // Draw every random number of an emission in a fixed order, used or not, so that changing one
    // probability does not shift the noise of later emissions.
    const bool start_burst = rng.bernoulli(opt.dropout_prob);
    const double burst_u = rng.uniform();
    const bool outlier = rng.bernoulli(opt.outlier_prob);
    const double outlier_m = rng.uniform(opt.outlier_min_m, opt.outlier_max_m);
    const std::size_t outlier_beacon = static_cast<std::size_t>(rng.uniform() * static_cast<double>(nb));
    double latency = std::clamp(rng.normal(opt.latency_mean_s, opt.latency_std_s), opt.latency_min_s, opt.latency_max_s);
    const double host_delay =
        std::clamp(rng.normal(opt.host_delay_mean_s, opt.host_delay_std_s), opt.host_delay_min_s, opt.host_delay_max_s);
    std::vector<double> noise(nb), miss(nb), nlos(nb, 0.0);
    for (std::size_t i = 0; i < nb; ++i) {
      noise[i] = rng.normal(0.0, opt.range_noise_m);
      miss[i] = rng.uniform();
    }
    if (opt.nlos_prob > 0) {
      for (std::size_t i = 0; i < nb; ++i) {
        const bool hit = rng.bernoulli(opt.nlos_prob);
        const double excess = -opt.nlos_excess_mean_m * std::log(1.0 - rng.uniform());
        nlos[i] = hit ? excess : 0.0;
      }
    }
    const std::size_t ranged = turn++ % std::max<std::size_t>(nb, 1);
    if (burst_left == 0 && start_burst) {
      // Geometric burst length with the configured mean.
      const double p = 1.0 / opt.dropout_mean_length;
      burst_left = 1 + static_cast<int>(std::floor(std::log(1.0 - burst_u) / std::log(1.0 - p + 1e-300)));
      if (p >= 1.0) burst_left = 1;
    }
    if (burst_left > 0 || in_outage(opt, t_emit)) {
      if (burst_left > 0) --burst_left;
      ++out.dropped;
      continue;
    }
    const Eigen::Vector3d p_hedge = T_map_base(gt.at(t_emit)) * calib.p_hedge_in_base;
    const double air = 1.0 + opt.temperature_coeff_per_c * (opt.temperature_offset_c + opt.temperature_rate_c_per_s * t_emit);
    // The device receives at t_emit + latency and reports that latency (time since emission);
    // the host stamps the fix on arrival, host_delay later, and nothing reports that part.
    const double t_device = t_emit + latency;
    double t_rx = t_device + host_delay;
    if (t_rx < prev_rx) t_rx = prev_rx;  // The serial stream delivers fixes in order.
    prev_rx = t_rx;
    used_pos.clear();
    used_range.clear();
    for (std::size_t i = 0; i < nb; ++i) {
      if (opt.round_robin && i != ranged) continue;
      IpsRange r;
      r.t = t_rx;
      r.time_since_emission_s = std::round(latency * 1000.0) / 1000.0;
      r.beacon_address = calib.beacons[i].address;
      r.valid = miss[i] >= opt.beacon_miss_prob;
      double d = (p_hedge - true_beacons[i].p_in_map).norm() * (air * scale[i]) + noise[i] + opt.range_bias_m + nlos[i];
      if (outlier && i == outlier_beacon) d += outlier_m;
      r.distance_m = r.valid ? std::max(d, 0.0) : 0.0;
      out.ranges.push_back(r);
      if (r.valid) {
        used_pos.push_back(calib.beacons[i].p_in_map);
        used_range.push_back(r.distance_m);
      }
    }
    if (opt.round_robin) continue;  // One range per emission: no fix.
    const bool outlier_used = outlier && miss[outlier_beacon] >= opt.beacon_miss_prob;
    IpsFix fix;
    fix.t = t_rx;
    fix.address = calib.hedge_address;
    fix.time_since_emission_s = std::round(latency * 1000.0) / 1000.0;  // The device reports whole ms.
    fix.flags = kIpsFlagTimestampMs;
    fix.p_hedge_in_map = last_fix;
    if (used_pos.size() >= 3) {
      const MultilaterationResult m = multilaterate(used_pos, used_range, Eigen::Vector3d(last_fix.x(), last_fix.y(), 0.0));
      if (m.converged) {
        fix.p_hedge_in_map = m.p;
        last_fix = m.p;
      } else {
        fix.flags |= kIpsFlagInvalid;
      }
    } else {
      fix.flags |= kIpsFlagInvalid;
    }
    if (!fix.valid()) ++out.invalid;
    if (outlier_used && fix.valid()) ++out.outliers;
    out.fixes.push_back(fix);
    out.truth.push_back(
        {t_rx, t_emit, t_rx - t_device, p_hedge, outlier_used ? outlier_m : 0.0, static_cast<int>(used_pos.size())});
  }
  return out;
}

}  // namespace fusionmap
