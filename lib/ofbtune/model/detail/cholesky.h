#pragma once
// Cholesky factor and solve of a small symmetric positive-definite matrix on plain arrays (no
// heap allocation; for n <= 8 about a tenth of the cost of Eigen's dynamic-size LLT). Used by
// plants whose M(q) is a full matrix.
#include <cmath>

namespace ofbtune {

/// M = L L^T for a symmetric positive-definite n x n M (row-major): writes L's strict lower
/// triangle (row-major) into L and 1 / L_ii on its diagonal (solves multiply instead of dividing).
/// A non-positive pivot gives a NaN, which a run reports as divergence.
inline void CholeskyFactor(const double* M, int n, double* L) {
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) {
      double s = M[i * n + j];
      for (int k = 0; k < j; ++k) s -= L[i * n + k] * L[j * n + k];
      L[i * n + j] = i == j ? 1.0 / std::sqrt(s) : s * L[j * n + j];
    }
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
