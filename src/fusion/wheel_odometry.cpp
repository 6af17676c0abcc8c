#include "fusion/wheel_odometry.hpp"

#include <cmath>

#include "core/angles.hpp"

namespace fusionmap::fusion {

Trajectory wheel_dead_reckoning(const std::vector<WheelTicks>& ticks, const Calibration& calib,
                                const Eigen::Vector3d& start) {
  Trajectory out;
  if (ticks.empty()) return out;
  const double m_per_tick = 2.0 * kPi * calib.wheel_radius_m / calib.ticks_per_rev;
  double x = start.x(), y = start.y(), th = start.z();
  out.reserve(ticks.size());
  out.push_back({ticks[0].t, {x, y, 0.0}, quat_from_yaw(th)});
  for (std::size_t k = 1; k < ticks.size(); ++k) {
    const double dl = static_cast<double>(ticks[k].left - ticks[k - 1].left) * m_per_tick;
    const double dr = static_cast<double>(ticks[k].right - ticks[k - 1].right) * m_per_tick;
    const double ds = 0.5 * (dl + dr), dth = (dr - dl) / calib.wheelbase_m;
    x += ds * std::cos(th + 0.5 * dth);
    y += ds * std::sin(th + 0.5 * dth);
    th += dth;
    out.push_back({ticks[k].t, {x, y, 0.0}, quat_from_yaw(wrap_angle(th))});
  }
  return out;
}

}  // namespace fusionmap::fusion
