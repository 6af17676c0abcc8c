#include "mapping/occupancy_grid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "core/error.hpp"
#include "io/csv.hpp"

namespace fusionmap::mapping {

namespace {
constexpr float kOccupied = 0.6190f;  // log(0.65 / 0.35)
constexpr float kFree = -1.4060f;     // log(0.196 / 0.804)

std::vector<Eigen::Vector2f> unique_cells(const std::vector<Eigen::Vector2f>& pts, double cell) {
  std::set<std::pair<int, int>> seen;
  std::vector<Eigen::Vector2f> out;
  for (const Eigen::Vector2f& p : pts) {
    const int ix = static_cast<int>(std::floor(p.x() / cell)), iy = static_cast<int>(std::floor(p.y() / cell));
    if (seen.insert({ix, iy}).second) {
      out.emplace_back(static_cast<float>((ix + 0.5) * cell), static_cast<float>((iy + 0.5) * cell));
    }
  }
  return out;
}
}  // namespace

LocalGrid make_local_grid(const Cloud& cloud_in_base, const Eigen::Vector3d& p_camera_in_base, const GridOptions& opt) {
  std::vector<Eigen::Vector2f> obstacles, ground;
  const Eigen::Vector3f camera = p_camera_in_base.cast<float>();
  const auto range2 = static_cast<float>(opt.max_range_m * opt.max_range_m);
  for (const ColouredPoint& q : cloud_in_base) {
    if ((q.p - camera).squaredNorm() > range2) continue;
    const float z = q.p.z();
    if (z < opt.ground_max_height_m) ground.push_back(q.p.head<2>());
    else if (z <= opt.obstacle_max_height_m) obstacles.push_back(q.p.head<2>());
  }
  LocalGrid g;
  g.obstacles = unique_cells(obstacles, opt.cell_size_m);
  g.ground = unique_cells(ground, opt.cell_size_m);
  g.sensor = p_camera_in_base.head<2>().cast<float>();
  return g;
}

int GlobalGrid::occupied() const {
  return static_cast<int>(std::count_if(log_odds.begin(), log_odds.end(), [](float l) { return l > kOccupied; }));
}

int GlobalGrid::free() const {
  return static_cast<int>(std::count_if(log_odds.begin(), log_odds.end(), [](float l) { return l < kFree; }));
}

namespace {
/// Walks the cells from a to b (Amanatides-Woo), calling f(ix, iy, last).
template <typename F>
void trace(const GlobalGrid& g, const Eigen::Vector2d& a, const Eigen::Vector2d& b, F f) {
  const Eigen::Vector2d pa = (a - g.origin_m) / g.cell_size_m, pb = (b - g.origin_m) / g.cell_size_m;
  int ix = static_cast<int>(std::floor(pa.x())), iy = static_cast<int>(std::floor(pa.y()));
  const int ex = static_cast<int>(std::floor(pb.x())), ey = static_cast<int>(std::floor(pb.y()));
  const Eigen::Vector2d d = pb - pa;
  const int sx = d.x() > 0 ? 1 : -1, sy = d.y() > 0 ? 1 : -1;
  const double inf = 1e300;
  const double tdx = d.x() != 0 ? std::abs(1.0 / d.x()) : inf, tdy = d.y() != 0 ? std::abs(1.0 / d.y()) : inf;
  double tx = d.x() != 0 ? (sx > 0 ? (ix + 1 - pa.x()) : (pa.x() - ix)) * tdx : inf;
  double ty = d.y() != 0 ? (sy > 0 ? (iy + 1 - pa.y()) : (pa.y() - iy)) * tdy : inf;
  for (int guard = 0; guard < 100000; ++guard) {
    const bool last = ix == ex && iy == ey;
    f(ix, iy, last);
    if (last) return;
    if (tx < ty) {
      ix += sx;
      tx += tdx;
    } else {
      iy += sy;
      ty += tdy;
    }
  }
}
}  // namespace

GlobalGrid assemble_grid(const std::vector<LocalGrid>& locals, const std::vector<Eigen::Isometry3d>& poses,
                         const GridOptions& opt) {
  if (locals.size() != poses.size()) throw Error("assemble_grid: one pose per local grid is needed");
  auto to_map = [](const Eigen::Isometry3d& T, const Eigen::Vector2f& p) {
    return Eigen::Vector2d((T * Eigen::Vector3d(p.x(), p.y(), 0.0)).head<2>());
  };
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (std::size_t i = 0; i < locals.size(); ++i) {
    auto grow = [&](const Eigen::Vector2f& p) {
      const Eigen::Vector2d m = to_map(poses[i], p);
      lo = lo.cwiseMin(m);
      hi = hi.cwiseMax(m);
    };
    grow(locals[i].sensor);
    for (const auto& p : locals[i].obstacles) grow(p);
    for (const auto& p : locals[i].ground) grow(p);
  }
  GlobalGrid g;
  g.cell_size_m = opt.cell_size_m;
  if (locals.empty()) return g;
  // Cells aligned to the map frame (their edges at multiples of the cell size, as RTAB-Map's
  // grid): the same place falls in the same cell whatever the data's extent, so that two maps of
  // one room share their cells. Two cells of margin on each side.
  const double margin = 2 * opt.cell_size_m;
  const Eigen::Vector2d first = ((lo.array() - margin) / opt.cell_size_m).floor().matrix();
  const Eigen::Vector2d last = ((hi.array() + margin) / opt.cell_size_m).floor().matrix();
  g.origin_m = first * opt.cell_size_m;
  g.width = static_cast<int>(last.x() - first.x()) + 1;
  g.height = static_cast<int>(last.y() - first.y()) + 1;
  g.log_odds.assign(static_cast<std::size_t>(g.width) * g.height, 0.0f);
  const auto clamp = static_cast<float>(opt.clamp_log_odds);
  auto add = [&](int ix, int iy, double v) {
    if (ix < 0 || iy < 0 || ix >= g.width || iy >= g.height) return;
    float& l = g.log_odds[static_cast<std::size_t>(iy) * g.width + ix];
    l = std::clamp(static_cast<float>(l + v), -clamp, clamp);
  };
  for (std::size_t i = 0; i < locals.size(); ++i) {
    const Eigen::Vector2d s = to_map(poses[i], locals[i].sensor);
    for (const auto& p : locals[i].ground) {
      trace(g, s, to_map(poses[i], p), [&](int ix, int iy, bool) { add(ix, iy, opt.miss_log_odds); });
    }
    for (const auto& p : locals[i].obstacles) {
      trace(g, s, to_map(poses[i], p), [&](int ix, int iy, bool last) {
        add(ix, iy, last ? opt.hit_log_odds : opt.miss_log_odds);
      });
    }
  }
  return g;
}

std::vector<uint8_t> map_server_values(const GlobalGrid& g) {
  std::vector<uint8_t> out(static_cast<std::size_t>(g.width) * g.height);
  for (int row = 0; row < g.height; ++row) {
    const int iy = g.height - 1 - row;  // The image's first row is the grid's top (largest y).
    for (int ix = 0; ix < g.width; ++ix) {
      const float l = g.at(ix, iy);
      out[static_cast<std::size_t>(row) * g.width + ix] = l > kOccupied ? 0 : (l < kFree ? 254 : 205);
    }
  }
  return out;
}

void write_grid(const std::string& stem_path, const GlobalGrid& g) {
  const std::string pgm = stem_path + ".pgm", yaml = stem_path + ".yaml";
  std::string img = fmt::format("P5\n# fusionmap map occupancy grid\n{} {}\n255\n", g.width, g.height);
  const std::vector<uint8_t> values = map_server_values(g);
  img.append(values.begin(), values.end());
  write_text_file(pgm, img);
  write_text_file(yaml, fmt::format("image: {}\nresolution: {:.6f}\norigin: [{:.6f}, {:.6f}, 0.0]\nnegate: 0\n"
                                    "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
                                    std::filesystem::path(pgm).filename().string(), g.cell_size_m, g.origin_m.x(),
                                    g.origin_m.y()));
}

}  // namespace fusionmap::mapping
