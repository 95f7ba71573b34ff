#pragma once
// The cancellation and progress hooks of SimulationOptions, polled by the integrators: cheap on
// every step, the flag and the clock looked at every 1024th.
#include <chrono>

#include "ofbtune/simulation/simulator.h"

namespace ofbtune {

class RunMonitor {
 public:
  RunMonitor(const SimulationOptions& options, double duration_s)
      : options_(options), duration_s_(duration_s), last_report_(std::chrono::steady_clock::now()) {}
  /// Call once per step at the time reached; true means stop (the cancel flag is set).
  bool ShouldStop(double t) {
    if ((++calls_ & 1023) != 0) return false;
    return Check(t);
  }

 private:
  bool Check(double t) {
    if (options_.cancel && options_.cancel->load(std::memory_order_relaxed)) return true;
    if (options_.progress) {
      auto now = std::chrono::steady_clock::now();
      if (now - last_report_ >= std::chrono::seconds(1)) {
        last_report_ = now;
        options_.progress(t, duration_s_);
      }
    }
    return false;
  }
  const SimulationOptions& options_;
  double duration_s_;
  long calls_ = 0;
  std::chrono::steady_clock::time_point last_report_;
};

}  // namespace ofbtune
