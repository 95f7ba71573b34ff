#include "ofbtune/detail/parallel_for.h"

#include <algorithm>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace ofbtune {

int WorkerCount(int threads) {
  return threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void ParallelFor(std::size_t count, int threads, const std::function<void(std::size_t index, int worker)>& task,
                 const std::atomic<bool>* cancel) {
  const int workers = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(WorkerCount(threads)),
                                                             std::max<std::size_t>(1, count)));
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex error_mutex;
  std::exception_ptr error;  // of the lowest index that threw
  std::size_t error_index = count;
  auto work = [&](int worker) {
    // The stop checks come before the hand-out: an index handed out always runs (see the header).
    while (!failed.load() && !(cancel && cancel->load())) {
      const std::size_t i = next.fetch_add(1);
      if (i >= count) return;
      try {
        task(i, worker);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (i < error_index) {
          error = std::current_exception();
          error_index = i;
        }
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(workers - 1));
  for (int w = 1; w < workers; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace ofbtune
