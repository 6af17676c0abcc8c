#pragma once
// Where each motion model's Jacobian F differs from the identity, as plain arrays sorted by row.
// No library types here: simd_kernels.cpp, compiled for AVX2, unrolls over these at compile time
// and must not instantiate inline library code (see simd_kernels.hpp).

namespace fusionmap::fusion::patterns {

enum class PatternId { kPlanar, kFull3D };

/// Planar state x y yaw vx vy vyaw ax ay bgz slip: rows 0..4 move (position, yaw, velocity).
struct Planar {
  static constexpr PatternId kId = PatternId::kPlanar;
  static constexpr int kDim = 10, kMovingRows = 5, kEntries = 17;
  static constexpr int kRow[kEntries] = {0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 2, 3, 3, 3, 4, 4, 4};
  static constexpr int kCol[kEntries] = {2, 3, 4, 6, 7, 2, 3, 4, 6, 7, 5, 4, 5, 6, 3, 5, 7};
};

/// Full 3D state x y z roll pitch yaw, their rates, three accelerations. Position rows depend on
/// orientation, velocity and acceleration; orientation rows on roll and pitch (through the
/// Euler-rate matrix) and the body rates; velocity rows on the accelerations.
struct Full3D {
  static constexpr PatternId kId = PatternId::kFull3D;
  static constexpr int kDim = 15, kMovingRows = 9, kEntries = 43;
  static constexpr int kRow[kEntries] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 2, 2, 2, 2,
                                         2, 2, 2, 2, 2, 3, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 6, 7, 8};
  static constexpr int kCol[kEntries] = {3, 4, 5, 6, 7, 8, 12, 13, 14, 3, 4, 5, 6, 7, 8, 12, 13, 14, 3, 4, 5, 6,
                                         7, 8, 12, 13, 14, 3, 4, 9, 10, 11, 3, 4, 10, 11, 3, 4, 10, 11, 12, 13, 14};
};

}  // namespace fusionmap::fusion::patterns
