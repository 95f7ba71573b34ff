#pragma once
// Cholesky factor and solve of a small symmetric positive-definite matrix on plain arrays (no
// heap allocation; for n <= 8 about a tenth of the cost of Eigen's dynamic-size LLT). Used by
// plants whose M(q) is a full matrix.
#include <cassert>

#include "ofbtune/model/detail/lanes.h"

namespace ofbtune {

/// M = L L^T for a symmetric positive-definite n x n M (row-major): writes L's strict lower
/// triangle (row-major) into L and 1 / L_ii on its diagonal (solves multiply instead of dividing).
/// A non-positive pivot gives a NaN, which a run reports as divergence. S is double, or Double2
/// for two matrices at once.
template <class S>
inline void CholeskyFactor(const S* M, int n, S* L) {
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) {
      S s = M[i * n + j];
      for (int k = 0; k < j; ++k) s -= L[i * n + k] * L[j * n + k];
      L[i * n + j] = i == j ? 1.0 / Sqrt(s) : s * L[j * n + j];
    }
}

/// CholeskyFactor of two n x n matrices in one pass (their two square-root and division chains
/// overlap): the same values.
inline void CholeskyFactorPair(const double* Ma, const double* Mb, int n, double* La, double* Lb) {
  assert(n <= 8);
  Double2 M[8 * 8], L[8 * 8];
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) M[i * n + j] = Double2{Ma[i * n + j], Mb[i * n + j]};
  CholeskyFactor(M, n, L);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) La[i * n + j] = L[i * n + j][0], Lb[i * n + j] = L[i * n + j][1];
}

/// x = (L L^T)^-1 x in place, L from CholeskyFactor.
inline void CholeskySolve(const double* L, int n, double* x) {
  for (int i = 0; i < n; ++i) {
    double s = x[i];
    for (int k = 0; k < i; ++k) s -= L[i * n + k] * x[k];
    x[i] = s * L[i * n + i];
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = x[i];
    for (int k = i + 1; k < n; ++k) s -= L[k * n + i] * x[k];
    x[i] = s * L[i * n + i];
  }
}

}  // namespace ofbtune
