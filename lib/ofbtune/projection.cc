#include "ofbtune/projection.h"

#include <cmath>

namespace ofbtune {

void ProjectedUpdate(const double* theta, const double* y, int rows, int cols, const double* gamma_row,
                     int gamma_size, double bound, double* theta_dot) {
  double norm2 = 0.0, theta_gamma_y = 0.0, theta_gamma_theta = 0.0;
  for (int r = 0; r < rows; ++r) {
    double g = gamma_row[gamma_size == 1 ? 0 : r];
    for (int c = 0; c < cols; ++c) {
      double th = theta[r * cols + c], gy = g * y[r * cols + c];
      theta_dot[r * cols + c] = gy;  // Gamma y
      norm2 += th * th;
      theta_gamma_y += th * gy;
      theta_gamma_theta += th * g * th;
    }
  }
  double b2 = bound * bound;
  double f = ((1.0 + kProjectionBand) * norm2 - b2) / (kProjectionBand * b2);  // proj in (8)
  if (f <= 0.0 || theta_gamma_y <= 0.0 || theta_gamma_theta <= 0.0) return;
  double scale = f * theta_gamma_y / theta_gamma_theta;
  for (int r = 0; r < rows; ++r) {
    double g = gamma_row[gamma_size == 1 ? 0 : r];
    for (int c = 0; c < cols; ++c) theta_dot[r * cols + c] -= scale * g * theta[r * cols + c];
  }
}

void ClampToBall(double* theta, int size, double bound) {
  double norm2 = 0.0;
  for (int i = 0; i < size; ++i) norm2 += theta[i] * theta[i];
  if (norm2 <= bound * bound) return;
  double s = bound / std::sqrt(norm2);
  for (int i = 0; i < size; ++i) theta[i] *= s;
}

}  // namespace ofbtune
