// The map measures against the simulated room (sim/map_truth.hpp), on points placed by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/map_truth.hpp"

namespace fusionmap {
namespace {

WorldOptions empty_room() {
  WorldOptions w;
  w.furniture.clear();
  return w;  // 6 x 5 x 2.8 m.
}

// A 1 m x 1 m patch of the wall x = 0 sampled every 5 mm covers its 100 x 100 cells of 1 cm once,
// however often it is sampled; points 2 cm off the wall cover nothing; the accuracy is their
// distance to the wall.
TEST(MapTruth, CoveredSurfaceCountsEachCellOnce) {
  const WorldOptions w = empty_room();
  const Scene scene(w);
  std::vector<Eigen::Vector3d> on, off;
  for (int i = 0; i < 200; ++i) {
    for (int j = 0; j < 200; ++j) {
      on.emplace_back(0.0, 2.0 + 0.005 * i + 0.0025, 1.0 + 0.005 * j + 0.0025);
      off.emplace_back(0.02, 2.0 + 0.005 * i + 0.0025, 1.0 + 0.005 * j + 0.0025);
    }
  }
  EXPECT_EQ(covered_surface_cells(scene, on), 100 * 100);
  std::vector<Eigen::Vector3d> twice = on;
  twice.insert(twice.end(), on.begin(), on.end());
  EXPECT_EQ(covered_surface_cells(scene, twice), 100 * 100);
  EXPECT_EQ(covered_surface_cells(scene, off), 0);
  const CloudAccuracy a = cloud_accuracy(scene, off);
  EXPECT_NEAR(a.mean_m, 0.02, 1e-9);
  EXPECT_NEAR(a.p95_m, 0.02, 1e-9);
  const NearestSurface n = scene.nearest_surface({0.02, 2.5, 1.5});
  EXPECT_EQ(n.face, 0);  // The room's -x face.
  EXPECT_NEAR(n.uv_m.x(), 2.5, 1e-12);
  EXPECT_NEAR(n.uv_m.y(), 1.5, 1e-12);
}

// A wall's points rotated by 1 degree about the room's centre and pushed 1 cm into the room:
// the fit gives the offset at the middle of their extent and the tilt, and the worst end.
TEST(MapTruth, WallFitGivesOffsetAndTilt) {
  const WorldOptions w = empty_room();
  const Scene scene(w);
  const double tilt = M_PI / 180.0;
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i <= 400; ++i) {
    const double y = 0.5 + 0.01 * i;  // 0.5 .. 4.5 m along the wall x = 6.
    for (double z : {0.5, 1.0, 1.5}) pts.emplace_back(6.0 - 0.01 - std::tan(tilt) * (y - 2.5), y, z);
  }
  const std::vector<WallFit> fits = fit_room_walls(scene, w, pts);
  ASSERT_EQ(fits.size(), 1u);
  EXPECT_EQ(fits[0].name, "x=max");
  EXPECT_NEAR(fits[0].offset_m, 0.01, 1e-6);
  EXPECT_NEAR(fits[0].tilt_rad, tilt, 1e-6);
  const double half = 0.5 * (fits[0].to_m - fits[0].from_m);
  EXPECT_NEAR(fits[0].worst_m, 0.01 + std::tan(tilt) * half, 1e-6);
}

}  // namespace
}  // namespace fusionmap
