#pragma once
// Random states and covariances for the filter's model tests.
#include "core/rng.hpp"
#include "fusion/state.hpp"

namespace fusionmap::fusion::test {

/// Every entry uniform in [-half_range, half_range] (keep it below pi/2 where pitch must stay
/// away from the Euler singularity).
template <int N>
Vec<N> random_state(Rng& r, double half_range) {
  Vec<N> x;
  for (int i = 0; i < N; ++i) x[i] = r.uniform(-half_range, half_range);
  return x;
}

/// A A^T + 0.1 I with A uniform in [-1, 1], exactly symmetric.
template <int N>
Mat<N> random_spd(Rng& r) {
  Mat<N> A;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) A(i, j) = r.uniform(-1, 1);
  Mat<N> P = A * A.transpose() + Mat<N>::Identity() * 0.1;
  symmetrize(P);  // The product's two triangles may differ in the last bit.
  return P;
}

}  // namespace fusionmap::fusion::test
