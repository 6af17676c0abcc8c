#pragma once
// Ultrasonic IPS (Marvelmind-style) simulator: ranges from the mobile beacon to each wall
// beacon, then the device's own multilateration, so the fix error depends on geometry.
// Defaults from the vendor figures the team collected (SENSORS.md).
#include <utility>
#include <vector>

#include "core/rng.hpp"
#include "io/dataset.hpp"
#include "sim/trajectory.hpp"

namespace fusionmap {

struct IpsSimOptions {
  double rate_hz = 12.0;             ///< Mean fix rate (SENSORS.md: 4 beacons gave 6-16 Hz), Hz.
  double period_jitter_s = 0.005;    ///< Std of each emission period's deviation from 1/rate, s.
  double latency_mean_s = 0.10;      ///< Mean delay from emission to receipt (60 ms at 16 Hz .. 150 ms at 7 Hz), s.
  double latency_std_s = 0.015;      ///< Std of the latency; it is clamped to [latency_min_s, latency_max_s].
  double latency_min_s = 0.06;       ///< Lowest latency, s.
  double latency_max_s = 0.15;       ///< Highest latency, s.
  /// Host-side delay the device does not report (USB/serial buffering, scheduling): each fix
  /// reaches the host this much after the device's own receive time, drawn per fix from
  /// N(mean, std) clamped to [min, max]. Fusion sees it only as an unexplained extra latency.
  double host_delay_mean_s = 0.015;
  double host_delay_std_s = 0.006;
  double host_delay_min_s = 0.005;
  double host_delay_max_s = 0.030;
  double range_noise_m = 0.012;      ///< Std of the white noise on each beacon distance, m.
  /// Air temperature minus the one the installation was calibrated at, deg C: every distance is
  /// scaled by 1 + temperature_coeff_per_c * offset (2 deg C: 0.34 %).
  double temperature_offset_c = 2.0;
  double temperature_coeff_per_c = 0.0017;  ///< Relative distance error per deg C (0.17 %/deg C).
  /// How fast the air warms during the run, deg C/s (the offset at time t is offset + rate t;
  /// a room that warms 4 deg C over an hour: 0.0011).
  double temperature_rate_c_per_s = 0.0;
  /// Systematic distance error per wall beacon, as a fraction of the distance: each beacon's
  /// fraction is drawn once per run, uniform in [min, max] with a random sign (the vendor's 1-3 %
  /// absolute error of an uncalibrated installation; 0 = calibrated).
  double beacon_scale_error_min = 0.0;
  double beacon_scale_error_max = 0.0;
  /// Std of the surveyed wall-beacon positions against the truth, per axis, m: the map the device
  /// multilaterates with and calibration.yaml carry the surveyed positions, the distances come
  /// from the true ones.
  double beacon_survey_std_m = 0.01;
  double beacon_miss_prob = 0.02;    ///< Chance that one wall beacon misses a pulse (occlusion).
  double dropout_prob = 0.01;        ///< Chance that a dropout burst (no fix at all) starts at a given emission.
  double dropout_mean_length = 3.0;  ///< Mean burst length in emissions (geometric).
  double outlier_prob = 0.02;        ///< Chance that a fix suffers multipath on one beacon.
  double outlier_min_m = 0.2;        ///< Smallest multipath excess distance, m.
  double outlier_max_m = 1.0;        ///< Largest multipath excess distance, m.
  /// UWB-style ranging: each emission ranges one anchor, the anchors in turn (two-way ranging
  /// round-robin), so no stamp has 3 ranges and the system gives no fix (ips.csv stays empty).
  bool round_robin = false;
  /// Added to every distance, m: the positive offset of UWB ranges (antenna delay left
  /// uncalibrated); 0.12 m in the libRSF Indoor UWB recording.
  double range_bias_m = 0.0;
  /// Chance that a range is non-line-of-sight: it gets a positive excess drawn from an exponential
  /// of mean nlos_excess_mean_m (a skewed, heavy tail). 0 draws nothing, so scenarios without it
  /// keep their random streams.
  double nlos_prob = 0.0;
  double nlos_excess_mean_m = 0.2;
  /// Windows [start, end] (s) in which the IPS gives no fix at all (a scripted outage).
  std::vector<std::pair<double, double>> outages;
  /// Paired mobile beacons: a second hedgehog on the robot, and the heading of the axis between
  /// the two in every valid fix (ips_heading.csv). Off by default (the paper's robot has one).
  bool paired_heading = false;
  double paired_baseline_m = 0.30;   ///< Distance between the two hedgehogs, m.
  /// Std of each hedgehog's position error that does not cancel between the two (their common
  /// error, from the beacons' survey and temperature, drops out of the heading), per axis, m.
  double paired_position_noise_m = 0.01;

  void validate(const std::string& where) const;
};

/// What really happened at each emission that produced a fix row (for tests and evaluation).
struct IpsTruth {
  double t = 0.0;        ///< Host receive time, equal to the matching IpsFix::t.
  double t_emit = 0.0;   ///< Emission time, s.
  double host_delay_s = 0.0;  ///< The unreported host delay in t, s.
  Eigen::Vector3d p_hedge_in_map = Eigen::Vector3d::Zero();  ///< True mobile beacon position, m.
  double outlier_m = 0.0;  ///< Multipath excess added to one range (0 = none), m.
  int beacons_used = 0;    ///< Ranges that went into the fix.
};

struct IpsSimOutput {
  std::vector<IpsFix> fixes;
  std::vector<IpsRange> ranges;
  std::vector<IpsTruth> truth;
  int emissions = 0;     ///< Emissions in the run.
  int dropped = 0;       ///< Emissions lost to dropouts and outages.
  int invalid = 0;       ///< Fix rows flagged invalid (fewer than 3 beacons heard).
  int outliers = 0;      ///< Fixes with multipath.
};

/// The beacons as measured when the system was set up: the truth plus survey noise
/// (beacon_survey_std_m per axis), drawn from `rng`.
std::vector<Beacon> surveyed_beacons(const IpsSimOptions& opt, const std::vector<Beacon>& truth, Rng& rng);

/// The paired beacons' heading for each valid fix: the axis's true direction at the emission plus
/// the bearing error of the two hedgehogs' independent position errors over the baseline (each
/// N(0, paired_position_noise_m) per axis; with outlier_prob one of them gets a multipath excess of
/// outlier_min_m..outlier_max_m in a random direction), quantised to 0.1 deg as the wire sends it.
/// Same stamps and latency field as the fix.
std::vector<IpsHeading> simulate_paired_heading(const IpsSimOptions& opt, const Calibration& calib, const GroundTruth& gt,
                                                const std::vector<IpsFix>& fixes, const std::vector<IpsTruth>& truth,
                                                Rng& rng);

/// Distances come from `true_beacons`; the device multilaterates with calib.beacons (its map).
IpsSimOutput simulate_ips(const IpsSimOptions& opt, const Calibration& calib, const std::vector<Beacon>& true_beacons,
                          const GroundTruth& gt, Rng& rng);

}  // namespace fusionmap
