#include "sim/map_truth.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace fusionmap {

namespace {
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}
}  // namespace

CloudAccuracy cloud_accuracy(const Scene& scene, const std::vector<Eigen::Vector3d>& points) {
  CloudAccuracy a;
  a.points = static_cast<long>(points.size());
  if (points.empty()) return a;
  std::vector<double> d;
  d.reserve(points.size());
  for (const Eigen::Vector3d& p : points) d.push_back(scene.distance_to_surface(p));
  for (double v : d) a.mean_m += v;
  a.mean_m /= static_cast<double>(d.size());
  a.median_m = quantile(d, 0.5);
  a.p95_m = quantile(d, 0.95);
  return a;
}

std::vector<std::uint64_t> surface_cell_ids(const Scene& scene, const std::vector<Eigen::Vector3d>& points,
                                            double cell_m, double tol_m) {
  std::vector<std::uint64_t> cells;
  cells.reserve(points.size());
  for (const Eigen::Vector3d& p : points) {
    const NearestSurface n = scene.nearest_surface(p);
    if (n.distance_m > tol_m) continue;
    // Face (16 bits) and the cell's u and v (24 bits each: 167 km at 1 cm).
    const auto u = static_cast<std::uint64_t>(std::floor(n.uv_m.x() / cell_m)) & 0xFFFFFF;
    const auto v = static_cast<std::uint64_t>(std::floor(n.uv_m.y() / cell_m)) & 0xFFFFFF;
    cells.push_back(static_cast<std::uint64_t>(n.face) << 48 | u << 24 | v);
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  return cells;
}

long covered_surface_cells(const Scene& scene, const std::vector<Eigen::Vector3d>& points, double cell_m,
                           double tol_m) {
  return static_cast<long>(surface_cell_ids(scene, points, cell_m, tol_m).size());
}

std::vector<WallFit> fit_room_walls(const Scene& scene, const WorldOptions& world,
                                    const std::vector<Eigen::Vector3d>& points, double band_m, long min_points) {
  const Eigen::Vector3d& L = world.room_size_m;
  struct Wall {
    const char* name;
    int face, axis;
    double at, into;  // The wall's coordinate on its axis, and the sign pointing into the room.
  };
  const Wall walls[4] = {{"x=0", 0, 0, 0.0, 1.0}, {"x=max", 1, 0, L.x(), -1.0}, {"y=0", 2, 1, 0.0, 1.0},
                         {"y=max", 3, 1, L.y(), -1.0}};
  std::vector<WallFit> out;
  for (const Wall& w : walls) {
    const int along = 1 - w.axis;
    std::vector<double> s, d;
    for (const Eigen::Vector3d& p : points) {
      if (p.z() < 0.3 || p.z() > L.z() - 0.3) continue;
      const double dist = (p[w.axis] - w.at) * w.into;
      if (std::abs(dist) > band_m || scene.nearest_surface(p).face != w.face) continue;
      s.push_back(p[along]);
      d.push_back(dist);
    }
    if (static_cast<long>(s.size()) < min_points) continue;
    // d = a + b (s - s_mid), least squares.
    WallFit f;
    f.name = w.name;
    f.points = static_cast<long>(s.size());
    f.from_m = quantile(s, 0.05);
    f.to_m = quantile(s, 0.95);
    const double mid = 0.5 * (f.from_m + f.to_m);
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double x = s[i] - mid;
      n += 1;
      sx += x;
      sy += d[i];
      sxx += x * x;
      sxy += x * d[i];
    }
    const double den = n * sxx - sx * sx;
    const double b = den > 0 ? (n * sxy - sx * sy) / den : 0.0;
    const double a = (sy - b * sx) / n;
    f.offset_m = a;
    f.tilt_rad = std::atan(b);
    const double half = 0.5 * (f.to_m - f.from_m);
    f.worst_m = std::max(std::abs(a - b * half), std::abs(a + b * half));
    out.push_back(f);
  }
  return out;
}

}  // namespace fusionmap
