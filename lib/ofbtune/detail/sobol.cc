#include "ofbtune/detail/sobol.h"

#include <array>
#include <cassert>

namespace ofbtune {
namespace {

// Joe & Kuo (2008), new-joe-kuo-6.21201, dimensions 2..20: degree s, coefficients a, m_1..m_s.
struct SobolPolynomial {
  int s;
  std::uint32_t a;
  std::array<std::uint32_t, 7> m;
};
constexpr SobolPolynomial kJoeKuo[kSobolDimensions - 1] = {
    {1, 0, {1}},          {2, 1, {1, 3}},          {3, 1, {1, 3, 1}},         {3, 2, {1, 1, 1}},
    {4, 1, {1, 1, 3, 3}}, {4, 4, {1, 3, 5, 13}},   {5, 2, {1, 1, 5, 5, 17}},  {5, 4, {1, 1, 5, 5, 5}},
    {5, 7, {1, 1, 7, 11, 19}},       {5, 11, {1, 1, 5, 1, 1}},         {5, 13, {1, 1, 1, 3, 11}},
    {5, 14, {1, 3, 5, 5, 31}},       {6, 1, {1, 3, 3, 9, 7, 49}},      {6, 13, {1, 1, 1, 15, 21, 21}},
    {6, 16, {1, 3, 1, 13, 27, 49}},  {6, 19, {1, 1, 1, 15, 7, 5}},     {6, 22, {1, 3, 1, 15, 13, 25}},
    {6, 25, {1, 1, 5, 5, 19, 61}},   {7, 1, {1, 3, 7, 11, 23, 15, 103}}};

constexpr int kBits = 32;
using Directions = std::array<std::array<std::uint32_t, kBits>, kSobolDimensions>;

Directions MakeDirections() {
  Directions v{};
  for (int b = 0; b < kBits; ++b) v[0][b] = std::uint32_t{1} << (kBits - 1 - b);  // dimension 1: van der Corput
  for (int d = 1; d < kSobolDimensions; ++d) {
    const SobolPolynomial& p = kJoeKuo[d - 1];
    for (int b = 0; b < kBits; ++b) {
      if (b < p.s) {
        v[d][b] = p.m[b] << (kBits - 1 - b);
        continue;
      }
      // v_b = v_{b-s} xor (v_{b-s} >> s) xor sum_{k=1}^{s-1} a_k v_{b-k} (Bratley & Fox; Joe & Kuo)
      std::uint32_t x = v[d][b - p.s] ^ (v[d][b - p.s] >> p.s);
      for (int k = 1; k < p.s; ++k)
        if ((p.a >> (p.s - 1 - k)) & 1u) x ^= v[d][b - k];
      v[d][b] = x;
    }
  }
  return v;
}

}  // namespace

std::uint32_t SobolBits(std::uint32_t index, int dimension) {
  assert(dimension >= 0 && dimension < kSobolDimensions);
  static const Directions v = MakeDirections();
  std::uint32_t x = 0;
  for (int b = 0; index != 0; ++b, index >>= 1)
    if (index & 1u) x ^= v[dimension][b];
  return x;
}

}  // namespace ofbtune
