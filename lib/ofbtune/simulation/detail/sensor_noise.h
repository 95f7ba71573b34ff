#pragma once
// Measured position q_m = quantize(q + n(t)) (SensorSpec). n(t) is Gaussian, drawn once per
// sensor sample k = floor(t * rate) and held; the draw is a pure function of (seed, k, joint),
// so it does not depend on the integrator, its stages or the thread.
#include <cstdint>
#include <vector>

#include "ofbtune/detail/hash.h"  // HashedUnit, HashedGaussian
#include "ofbtune/model/scenario.h"

namespace ofbtune {

class SensorNoise {
 public:
  SensorNoise(const SensorSpec& spec, int n);
  bool active() const { return noisy_ || quantization_ > 0.0; }
  /// True if the additive noise is on (otherwise Noise() is zero and Measure() ignores it).
  bool noisy() const { return noisy_; }
  /// The additive noise n(t) per joint (zero when off).
  void Noise(double t, double* noise) const;
  /// q_m = quantize(q + noise) (noise is not read unless noisy()).
  void Measure(const double* q, const double* noise, double* q_measured) const;
  /// Times in (0, duration) where the held noise changes (sensor sample instants), if noisy.
  std::vector<double> Breakpoints(double duration_s) const;

 private:
  int n_;
  bool noisy_ = false;
  std::vector<double> std_;
  double quantization_, rate_hz_;
  std::uint64_t seed_;
};

}  // namespace ofbtune
