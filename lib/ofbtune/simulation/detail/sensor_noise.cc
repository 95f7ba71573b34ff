#include "ofbtune/simulation/detail/sensor_noise.h"

#include <cmath>

namespace ofbtune {
namespace {
std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
double ToUnit(std::uint64_t x) { return ((x >> 11) + 0.5) * (1.0 / 9007199254740992.0); }  // (0, 1)
}  // namespace

double HashedUnit(std::uint64_t seed, std::uint64_t index, std::uint64_t stream) {
  return ToUnit(SplitMix64(seed ^ SplitMix64(index ^ SplitMix64(stream + 0x1234567ull))));
}

double HashedGaussian(std::uint64_t seed, std::uint64_t index, std::uint64_t stream) {
  std::uint64_t h = SplitMix64(seed ^ SplitMix64(index ^ SplitMix64(stream + 0x1234567ull)));
  double u1 = ToUnit(h), u2 = ToUnit(SplitMix64(h));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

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
