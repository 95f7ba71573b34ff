#pragma once
// Helpers of the benchmarks: medians, the calling thread's CPU time, the load average.
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

namespace ofbtune::bench {

inline double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// CPU time of the calling thread, s (less disturbed than wall time on a shared machine).
inline double ThreadSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

/// The 1, 5 and 15 minute load averages from /proc/loadavg ("?" where it cannot be read).
inline std::string LoadAverage() {
  double one = 0, five = 0, fifteen = 0;
  FILE* f = std::fopen("/proc/loadavg", "r");
  const bool ok = f && std::fscanf(f, "%lf %lf %lf", &one, &five, &fifteen) == 3;
  if (f) std::fclose(f);
  if (!ok) return "?";
  char text[64];
  std::snprintf(text, sizeof text, "%.2f %.2f %.2f", one, five, fifteen);
  return text;
}

}  // namespace ofbtune::bench
