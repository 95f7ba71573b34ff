#pragma once
// Shared by the fuzz targets: bad input (InputError) is a normal outcome; anything else that
// escapes (another exception, a crash, a sanitizer report, a failed check) is a finding.
#include <sys/time.h>
#include <unistd.h>

#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "ofbtune/error.h"

namespace ofbtune_fuzz {

/// Calls `handler` (on `signal`) once `seconds` of CPU time have passed, unless destroyed first:
/// `timer` is ITIMER_PROF (user + system time, SIGPROF) or ITIMER_VIRTUAL (user time, SIGVTALRM).
class CpuTimer {
 public:
  CpuTimer(int timer, int signal, void (*handler)(int), double seconds) : timer_(timer) {
    struct sigaction action {};
    action.sa_handler = handler;
    ::sigaction(signal, &action, nullptr);
    Arm(seconds);
  }
  ~CpuTimer() { Arm(0.0); }
  CpuTimer(const CpuTimer&) = delete;
  CpuTimer& operator=(const CpuTimer&) = delete;

 private:
  void Arm(double seconds) const {
    itimerval t{};
    t.it_value.tv_sec = static_cast<long>(seconds);
    t.it_value.tv_usec = static_cast<long>((seconds - static_cast<long>(seconds)) * 1e6);
    ::setitimer(timer_, &t, nullptr);
  }
  int timer_;
};

/// Holds one input to `seconds` of CPU time (ITIMER_PROF, SIGPROF): over it, the target aborts
/// and libFuzzer saves the input. libFuzzer's own -timeout counts wall time, which a shared
/// machine stretches for a fuzzer under nice -n 19; the CPU time is what the input itself costs.
class CpuTimeLimit : public CpuTimer {
 public:
  explicit CpuTimeLimit(double seconds = 1.0) : CpuTimer(ITIMER_PROF, SIGPROF, &OverLimit, seconds) {}

 private:
  static void OverLimit(int) {
    static const char message[] = "fuzz: the input took more than its CPU-time limit (1 s)\n";
    (void)!::write(2, message, sizeof message - 1);
    std::abort();
  }
};

/// Runs `body` within 1 s of CPU time, swallowing InputError only.
template <class Body>
void AcceptInputError(Body&& body) {
  const CpuTimeLimit limit;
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
