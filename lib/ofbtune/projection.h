#pragma once
// The smooth projection operator of (8) (cf. the paper's refs [28], [29]; Lavretsky-Wise form):
// with f(theta) = ((1 + eps) |theta|^2 - bound^2) / (eps bound^2), the update
//   theta_dot = Gamma y - f Gamma theta (theta^T Gamma y) / (theta^T Gamma theta)
// when f > 0 and theta^T Gamma y > 0, else Gamma y. It is Lipschitz in (theta, y), equals Gamma y
// inside |theta| <= bound / sqrt(1 + eps), and keeps |theta| <= bound (at |theta| = bound the
// radial part of theta_dot is exactly zero). Gamma is diagonal: gamma_row[r] scales row r of the
// matrix theta (rows x cols, row-major).
namespace ofbtune {

/// The smoothing band eps of the projection (fraction of bound^2).
constexpr double kProjectionBand = 0.1;

/// theta_dot = Gamma proj(theta, y) for a rows x cols matrix, with a diagonal Gamma acting on
/// rows (gamma_row has `rows` entries, or 1 entry for a scalar Gamma).
void ProjectedUpdate(const double* theta, const double* y, int rows, int cols, const double* gamma_row,
                     int gamma_size, double bound, double* theta_dot);

/// Scales theta back onto the ball |theta|_F <= bound if it is outside (a discrete-time
/// safeguard after a fixed step; the continuous projection never needs it).
void ClampToBall(double* theta, int size, double bound);

}  // namespace ofbtune
