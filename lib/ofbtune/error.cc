#include "ofbtune/error.h"

#include <cstdio>

namespace ofbtune {

std::string FormatNumber(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  return buffer;
}

}  // namespace ofbtune
