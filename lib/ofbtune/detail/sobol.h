#pragma once
// The project's one Sobol generator (internal): Joe & Kuo (2008) direction numbers, 32 bits,
// natural (binary) order. Its users: the plant-uncertainty draws (model/uncertainty.h, Gray-code
// order, unshifted) and the campaign samples (campaign/campaign.h, digitally shifted, origin skipped).
#include <cstdint>

namespace ofbtune {

/// The dimensions of the direction-number table (dimension 1, van der Corput, and Joe & Kuo's 2..20).
constexpr int kSobolDimensions = 20;

/// Coordinate `dimension` (0-based, < kSobolDimensions) of point `index` of the Sobol sequence in
/// natural order, as the 32-bit integer x with value x / 2^32: the xor of the direction numbers
/// v_b over the set bits b of `index` (point 0 is the origin). Gray-code order (scipy's, the
/// order of Antonov & Saleev) is point index ^ (index >> 1) of this one.
std::uint32_t SobolBits(std::uint32_t index, int dimension);

/// x / 2^32 in [0, 1): exact in a double.
inline double SobolUnit(std::uint32_t x) { return static_cast<double>(x) * (1.0 / 4294967296.0); }

}  // namespace ofbtune
