#include "sim/imu_sim.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "sim/pose_helpers.hpp"

namespace fusionmap {

void ImuSimOptions::validate(const std::string& where) const {
  auto need = [&](bool ok, const char* key, const char* why) {
    if (!ok) throw ConfigError(where, std::string("sensors.imu.") + key, why);
  };
  need(gyro_rate_hz > 0 && gyro_rate_hz <= 2000, "gyro_rate_hz", "must be in (0, 2000]");
  need(accel_rate_hz > 0 && accel_rate_hz <= 2000, "accel_rate_hz", "must be in (0, 2000]");
  need(accel_time_offset_s >= 0 && accel_time_offset_s < 1.0 / accel_rate_hz, "accel_time_offset_s",
       "must be >= 0 and < one accel period");
  need(gyro_noise_density >= 0, "gyro_noise_density", "must be >= 0");
  need(gyro_bias_rw >= 0, "gyro_bias_rw", "must be >= 0");
  need(accel_noise_density >= 0, "accel_noise_density", "must be >= 0");
  need(accel_bias_rw >= 0, "accel_bias_rw", "must be >= 0");
  need(gyro_scale_error_std >= 0 && gyro_scale_error_std < 0.1, "gyro_scale_error_std", "must be in [0, 0.1)");
  need(accel_scale_error_std >= 0 && accel_scale_error_std < 0.1, "accel_scale_error_std", "must be in [0, 0.1)");
  need(gyro_misalignment_std_deg >= 0 && gyro_misalignment_std_deg < 5, "gyro_misalignment_std_deg",
       "must be in [0, 5) degrees");
  need(accel_misalignment_std_deg >= 0 && accel_misalignment_std_deg < 5, "accel_misalignment_std_deg",
       "must be in [0, 5) degrees");
  need(stamp_delay_min_s >= 0 && stamp_delay_min_s <= stamp_delay_max_s && stamp_delay_max_s < 0.1,
       "stamp_delay_min_s", "must satisfy 0 <= min <= max < 0.1 s");
}

Eigen::Matrix3d imu_error_matrix(double scale_std, double misalignment_std_deg, Rng& rng) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  const double mis = misalignment_std_deg * kPi / 180.0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) M(i, j) += rng.normal(0.0, i == j ? scale_std : mis);
  }
  return M;
}

namespace {

/// Angular velocity and specific force of the IMU, in the IMU frame, at state s.
void ideal_imu(const KinematicState& s, const Eigen::Isometry3d& T_base_imu, Eigen::Vector3d& omega_imu,
               Eigen::Vector3d& f_imu) {
  const Eigen::Matrix3d R_map_base = T_map_base(s).linear();
  const Eigen::Matrix3d R_base_imu = T_base_imu.linear();
  const Eigen::Vector3d omega_base(0.0, 0.0, s.w);
  const Eigen::Vector3d alpha_base(0.0, 0.0, s.alpha);
  const Eigen::Vector3d r = T_base_imu.translation();  // IMU lever arm in base_link.
  // Acceleration of the IMU point, in base_link: a_base + alpha x r + omega x (omega x r).
  const Eigen::Vector3d a_body(s.ax_body(), s.ay_body(), 0.0);
  const Eigen::Vector3d a_imu_base = a_body + alpha_base.cross(r) + omega_base.cross(omega_base.cross(r));
  const Eigen::Vector3d g_map(0.0, 0.0, -kGravity);
  const Eigen::Vector3d f_base = a_imu_base - R_map_base.transpose() * g_map;  // Specific force.
  omega_imu = R_base_imu.transpose() * omega_base;
  f_imu = R_base_imu.transpose() * f_base;
}

}  // namespace

std::vector<ImuSample> simulate_imu(const ImuSimOptions& opt, const Calibration& calib, const GroundTruth& gt,
                                    Rng& rng) {
  std::vector<ImuSample> gyro, accel;
  Rng rng_accel(rng.next_u64(), "accel");
  Rng rng_errors(rng.next_u64(), "imu_errors");
  const Eigen::Matrix3d M_gyro = imu_error_matrix(opt.gyro_scale_error_std, opt.gyro_misalignment_std_deg, rng_errors);
  const Eigen::Matrix3d M_accel = imu_error_matrix(opt.accel_scale_error_std, opt.accel_misalignment_std_deg, rng_errors);
  // Host arrival stamps: the sampling instant plus a delay nobody reports, in order per stream.
  auto stamp = [&, prev = std::array<double, 2>{-1e300, -1e300}](double t, int stream) mutable {
    const double s = std::max(t + rng_errors.uniform(opt.stamp_delay_min_s, opt.stamp_delay_max_s), prev[stream]);
    prev[stream] = s;
    return s;
  };
  {
    Eigen::Vector3d bias = opt.gyro_bias;
    const double dt = 1.0 / opt.gyro_rate_hz;
    const double sigma = opt.gyro_noise_density * std::sqrt(opt.gyro_rate_hz);
    const double sigma_bias = opt.gyro_bias_rw * std::sqrt(dt);
    for (int k = 0; k * dt <= gt.duration(); ++k) {
      Eigen::Vector3d w, f;
      ideal_imu(gt.at(k * dt), calib.T_base_imu, w, f);
      const Eigen::Vector3d noise(rng.normal(), rng.normal(), rng.normal());
      gyro.push_back({stamp(k * dt, 0), ImuKind::kGyro, M_gyro * w + bias + sigma * noise});
      bias += sigma_bias * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    }
  }
  {
    Eigen::Vector3d bias = opt.accel_bias;
    const double dt = 1.0 / opt.accel_rate_hz;
    const double sigma = opt.accel_noise_density * std::sqrt(opt.accel_rate_hz);
    const double sigma_bias = opt.accel_bias_rw * std::sqrt(dt);
    for (int k = 0; opt.accel_time_offset_s + k * dt <= gt.duration(); ++k) {
      const double t = opt.accel_time_offset_s + k * dt;
      Eigen::Vector3d w, f;
      ideal_imu(gt.at(t), calib.T_base_imu, w, f);
      const Eigen::Vector3d noise(rng_accel.normal(), rng_accel.normal(), rng_accel.normal());
      accel.push_back({stamp(t, 1), ImuKind::kAccel, M_accel * f + bias + sigma * noise});
      bias += sigma_bias * Eigen::Vector3d(rng_accel.normal(), rng_accel.normal(), rng_accel.normal());
    }
  }
  // Merge the two streams by time, as the driver delivers them.
  std::vector<ImuSample> out;
  out.reserve(gyro.size() + accel.size());
  std::merge(gyro.begin(), gyro.end(), accel.begin(), accel.end(), std::back_inserter(out),
             [](const ImuSample& a, const ImuSample& b) { return a.t < b.t; });
  return out;
}

}  // namespace fusionmap
