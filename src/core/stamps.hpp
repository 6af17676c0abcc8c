#pragma once
// Timestamp matching shared by trajectory evaluation and RGB-D input.
#include <cstddef>
#include <utility>
#include <vector>

namespace fusionmap {

/// The TUM RGB-D benchmark's associate.py: one-to-one pairs (i, j) with |a[i] - (b[j] + offset_b)|
/// < max_diff, closest pairs first; returned sorted by i. Both inputs must be sorted.
std::vector<std::pair<std::size_t, std::size_t>> associate_greedy(const std::vector<double>& a,
                                                                  const std::vector<double>& b, double max_diff,
                                                                  double offset_b = 0.0);

}  // namespace fusionmap
