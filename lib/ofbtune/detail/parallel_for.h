#pragma once
// The project's one thread pool (internal): N workers take task indices from a shared counter.
#include <atomic>
#include <cstddef>
#include <functional>

namespace ofbtune {

/// The number of workers `threads` asks for: itself if > 0, else the hardware concurrency (at
/// least 1).
int WorkerCount(int threads);

/// Runs task(index, worker) for index = 0, 1, ..., count - 1 on WorkerCount(threads) workers, at
/// most `count`. Worker 0 is the caller's thread, so one worker (threads = 1, or count <= 1) runs
/// every task inline, in index order, with no thread started. The contract:
///  - Indices are handed out in increasing order, and a task that was handed out always runs to
///    its end: the tasks that ran are always a prefix 0..m-1 of the indices, on any thread count.
///  - Failure: an exception from a task is kept; no index is handed out after it (the tasks
///    already running finish). After the join, the exception of the LOWEST index that threw is
///    rethrown: since every index below a failing one was handed out and so ran, that is the
///    lowest-index task that throws, whatever the thread count and timing.
///  - Cancel: once *cancel is true no index is handed out; the tasks running finish, and
///    ParallelFor returns normally (the caller tells from its own results which tasks ran).
/// Each task must depend only on its index (and write only its own slot), so that the results do
/// not depend on which worker ran what; `worker` (0 .. workers-1) is for per-thread state only.
void ParallelFor(std::size_t count, int threads, const std::function<void(std::size_t index, int worker)>& task,
                 const std::atomic<bool>* cancel = nullptr);

}  // namespace ofbtune
