// Fuzzes the LO:HI:N grid axes of `ofbverify region` (--alpha, --k), GridAxis::Parse
// (lib/ofbtune/certificate/region.cc). Property: an accepted axis has N finite values from LO to
// HI, in order.
#include <cmath>

#include "fuzz_util.h"
#include "ofbtune/certificate/region.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ofbtune_fuzz::AcceptInputError([&] {
    const ofbtune::GridAxis a = ofbtune::GridAxis::Parse(ofbtune_fuzz::Text(data, size), "--alpha");
    if (a.n > 100000) return;  // valid but slow to enumerate; the parse itself is what is fuzzed
    const std::vector<double> v = a.Values();
    if (static_cast<int>(v.size()) != a.n || v.front() != a.lo) ofbtune_fuzz::Fail("grid does not start at LO");
    for (size_t i = 0; i < v.size(); ++i) {
      if (!std::isfinite(v[i]) || v[i] <= 0.0 || v[i] > a.hi * (1 + 1e-12)) ofbtune_fuzz::Fail("grid value outside (0, HI]");
      if (i > 0 && v[i] < v[i - 1]) ofbtune_fuzz::Fail("grid values not in order");
    }
  });
  return 0;
}
