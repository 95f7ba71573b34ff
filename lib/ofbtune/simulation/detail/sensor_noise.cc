#include "ofbtune/simulation/detail/sensor_noise.h"

#include <cmath>

namespace ofbtune {

SensorNoise::SensorNoise(const SensorSpec& spec, int n)
    : n_(n), std_(spec.noise_std_rad), quantization_(spec.quantization_rad), rate_hz_(spec.rate_hz),
      seed_(spec.seed) {
  for (double s : std_) noisy_ = noisy_ || s > 0.0;
}

void SensorNoise::Noise(double t, double* noise) const {
  if (!noisy_) {
    for (int j = 0; j < n_; ++j) noise[j] = 0.0;
    return;
  }
  std::uint64_t k = static_cast<std::uint64_t>(std::floor(t * rate_hz_ + 1e-9));
  for (int j = 0; j < n_; ++j) noise[j] = std_[j] * HashedGaussian(seed_, k, j);
}

void SensorNoise::Measure(const double* q, const double* noise, double* qm) const {
  for (int j = 0; j < n_; ++j) {
    double v = noisy_ ? q[j] + noise[j] : q[j];
    qm[j] = quantization_ > 0.0 ? quantization_ * std::round(v / quantization_) : v;
  }
}

std::vector<double> SensorNoise::Breakpoints(double duration_s) const {
  std::vector<double> out;
  if (!noisy_) return out;
  for (long k = 1; k / rate_hz_ < duration_s; ++k) out.push_back(k / rate_hz_);
  return out;
}

}  // namespace ofbtune
