#pragma once
// Shared by the fuzz targets: bad input (InputError) is a normal outcome; anything else that
// escapes (another exception, a crash, a sanitizer report, a failed check) is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "ofbtune/error.h"

namespace ofbtune_fuzz {

/// Runs `body`, swallowing InputError only.
template <class Body>
void AcceptInputError(Body&& body) {
  try {
    body();
  } catch (const ofbtune::InputError&) {
  }
}

/// A property of an accepted input does not hold: report it and abort (libFuzzer saves the input).
[[noreturn]] inline void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz property violated: %s\n", what.c_str());
  std::abort();
}

inline std::string Text(const uint8_t* data, size_t size) { return std::string(reinterpret_cast<const char*>(data), size); }

}  // namespace ofbtune_fuzz
