#pragma once
// Cholesky (L D L^T) factor and solve of a small symmetric positive-definite matrix on plain arrays (no
// heap allocation; for n <= 8 about a tenth of the cost of Eigen's dynamic-size LLT). Used by
// plants whose M(q) is a full matrix.
#include <cassert>
#include <limits>

#include "ofbtune/model/detail/lanes.h"

namespace ofbtune {

/// 1 / d for a pivot d > 0, else NaN (per lane).
inline double InversePivot(double d) { return d > 0.0 ? 1.0 / d : std::numeric_limits<double>::quiet_NaN(); }
inline Double2 InversePivot(Double2 d) { return Double2{InversePivot(d[0]), InversePivot(d[1])}; }

/// M = L D L^T (the square-root-free Cholesky factorisation) for a symmetric positive-definite
/// n x n M (row-major), L unit lower triangular: writes L's strict lower triangle (row-major)
/// into L and 1 / D_i on its diagonal (no square root in the factor, no division in a solve).
/// A pivot D_i that is not > 0 (M not positive definite) gives a NaN there, which a run reports
/// as divergence. S is double, or Double2 for two matrices at once.
template <class S>
inline void CholeskyFactor(const S* M, int n, S* L) {
  assert(n <= 8);
  for (int i = 0; i < n; ++i) {
    S t[8];  // t_j = L_ij D_j
    S d = M[i * n + i];
    for (int j = 0; j < i; ++j) {
      S s = M[i * n + j];
      for (int k = 0; k < j; ++k) s -= t[k] * L[j * n + k];
      t[j] = s;
      L[i * n + j] = s * L[j * n + j];
      d -= s * L[i * n + j];
    }
    L[i * n + i] = InversePivot(d);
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

/// x = (L D L^T)^-1 x in place, L from CholeskyFactor.
inline void CholeskySolve(const double* L, int n, double* x) {
  for (int i = 0; i < n; ++i) {  // L y = x
    double s = x[i];
    for (int k = 0; k < i; ++k) s -= L[i * n + k] * x[k];
    x[i] = s;
  }
  for (int i = n - 1; i >= 0; --i) {  // L^T x = D^-1 y
    double s = x[i] * L[i * n + i];
    for (int k = i + 1; k < n; ++k) s -= L[k * n + i] * x[k];
    x[i] = s;
  }
}

}  // namespace ofbtune
