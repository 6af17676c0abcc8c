#include "core/stamps.hpp"

#include <algorithm>
#include <cmath>

namespace fusionmap {

std::vector<std::pair<std::size_t, std::size_t>> associate_greedy(const std::vector<double>& a,
                                                                  const std::vector<double>& b, double max_diff,
                                                                  double offset_b) {
  struct Candidate {
    double diff;
    std::size_t i, j;
  };
  std::vector<Candidate> c;
  std::size_t lo = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    while (lo < b.size() && b[lo] + offset_b <= a[i] - max_diff) ++lo;
    for (std::size_t j = lo; j < b.size() && b[j] + offset_b < a[i] + max_diff; ++j) {
      c.push_back({std::abs(a[i] - (b[j] + offset_b)), i, j});
    }
  }
  std::stable_sort(c.begin(), c.end(), [](const Candidate& x, const Candidate& y) { return x.diff < y.diff; });
  std::vector<bool> used_a(a.size(), false), used_b(b.size(), false);
  std::vector<std::pair<std::size_t, std::size_t>> m;
  for (const Candidate& x : c) {
    if (used_a[x.i] || used_b[x.j]) continue;
    used_a[x.i] = used_b[x.j] = true;
    m.emplace_back(x.i, x.j);
  }
  std::sort(m.begin(), m.end());
  return m;
}

}  // namespace fusionmap
