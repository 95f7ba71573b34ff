#include "ofbtune_cli/interrupt.h"

#include <csignal>

namespace ofbtune {
namespace {

std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal flag must be async-signal-safe");
struct sigaction g_previous_int {}, g_previous_term {};

// The first signal asks the work to stop; the default comes back so that a second one kills
// (signal() is async-signal-safe).
extern "C" void OnSignal(int signal) {
  g_interrupted.store(true);
  std::signal(signal, SIG_DFL);
}

}  // namespace

InterruptGuard::InterruptGuard() {
  g_interrupted.store(false);
  struct sigaction action {};
  action.sa_handler = OnSignal;
  action.sa_flags = SA_RESTART;  // a blocked read (e.g. of a pipe) goes on; the flag is polled after it
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, &g_previous_int);
  ::sigaction(SIGTERM, &action, &g_previous_term);
}

InterruptGuard::~InterruptGuard() {
  ::sigaction(SIGINT, &g_previous_int, nullptr);
  ::sigaction(SIGTERM, &g_previous_term, nullptr);
}

const std::atomic<bool>& InterruptFlag() { return g_interrupted; }

}  // namespace ofbtune
