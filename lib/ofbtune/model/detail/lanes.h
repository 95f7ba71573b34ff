#pragma once
// Two doubles computed as one (the GCC/Clang vector extension: SSE2 on x86-64, plain code on other
// targets), for two plants of one robot evaluated together at one q (ChainDynamicsPair,
// CholeskyFactorPair). Arithmetic with a double applies it to both lanes.
#include <cmath>

namespace ofbtune {

typedef double Double2 __attribute__((vector_size(2 * sizeof(double))));

inline double Sqrt(double x) { return std::sqrt(x); }
inline Double2 Sqrt(Double2 x) { return Double2{std::sqrt(x[0]), std::sqrt(x[1])}; }

}  // namespace ofbtune
