#pragma once
// Wall-time bounds in tests catch hangs, not slowness: a sanitizer build (scripts/sanitize.sh sets
// OFBTUNE_TEST_TIME_SCALE) runs several times slower, so every such bound is multiplied by this.
#include <cstdlib>

namespace ofbtune::testing {

/// OFBTUNE_TEST_TIME_SCALE if set to a number >= 1, else 1.
inline double TimeScale() {
  const char* text = std::getenv("OFBTUNE_TEST_TIME_SCALE");
  const double scale = text ? std::atof(text) : 1.0;
  return scale >= 1.0 ? scale : 1.0;
}

}  // namespace ofbtune::testing
