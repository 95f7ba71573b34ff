#pragma once
// The project's one integer hash (internal): SplitMix64 (Steele, Lea & Flood 2014), and the
// pure-function draws built on it, so that a random number depends on (seed, index) only, never
// on a shared generator, a thread or an evaluation order.
#include <cmath>
#include <cstdint>

namespace ofbtune {

/// SplitMix64's output function (Stafford's variant 13) of the state z.
constexpr std::uint64_t Mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
/// SplitMix64's golden-ratio increment 2^64 / phi.
constexpr std::uint64_t kGoldenGamma = 0x9E3779B97F4A7C15ull;
/// One SplitMix64 step from the state x: Mix64(x + gamma).
constexpr std::uint64_t SplitMix64(std::uint64_t x) { return Mix64(x + kGoldenGamma); }

/// The top 53 bits of x as a double in [0, 1).
constexpr double UnitFromBits(std::uint64_t x) { return static_cast<double>(x >> 11) * (1.0 / 9007199254740992.0); }
/// The top 53 bits of x as a double in (0, 1) (the midpoint of its cell: never 0, so log is finite).
constexpr double OpenUnitFromBits(std::uint64_t x) { return (static_cast<double>(x >> 11) + 0.5) * (1.0 / 9007199254740992.0); }

/// The hash of (seed, index, stream) the draws below share.
constexpr std::uint64_t HashOf(std::uint64_t seed, std::uint64_t index, std::uint64_t stream) {
  return SplitMix64(seed ^ SplitMix64(index ^ SplitMix64(stream + 0x1234567ull)));
}
/// A uniform draw in (0, 1) from (seed, index, stream).
inline double HashedUnit(std::uint64_t seed, std::uint64_t index, std::uint64_t stream) {
  return OpenUnitFromBits(HashOf(seed, index, stream));
}
/// A standard normal draw from (seed, index, stream) by Box-Muller.
inline double HashedGaussian(std::uint64_t seed, std::uint64_t index, std::uint64_t stream) {
  const std::uint64_t h = HashOf(seed, index, stream);
  const double u1 = OpenUnitFromBits(h), u2 = OpenUnitFromBits(SplitMix64(h));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

}  // namespace ofbtune
