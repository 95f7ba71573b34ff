#include "cancellable.h"

namespace ofbtune::python {

std::atomic<bool> g_sigint{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");
extern "C" void OnSigint(int) { g_sigint.store(true); }

}  // namespace ofbtune::python
