#include "ofbtune/mpi/distributor.h"

#include <mpi.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <climits>
#include <cstdio>
#include <exception>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "ofbtune/error.h"

namespace ofbtune::mpi {
namespace {

// Messages: a worker thread sends kRequest (payload: the rows of the points it finished, each
// ending in kRowEnd; empty at first) and waits for kAssign (payload: the next indices, none =
// stop). A worker rank first sends kHello with its thread count. Guided hand-out: a request gets
// remaining / (4 x all threads) points, 1 to 32, so that the round trip is paid once per chunk
// while the end of the campaign still balances point by point.
constexpr int kHello = 1, kRequest = 2, kAssign = 3;
constexpr int kMaxChunk = 32;

// A local dispenser of rank 0's todo list, shared by its threads and the remote requests.
class Dispenser {
 public:
  Dispenser(const std::vector<long>& todo, const std::function<bool()>& stop, long threads)
      : todo_(todo), stop_(stop), threads_(std::max(1L, threads)) {}
  std::vector<long> Next(bool chunked) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (next_ >= todo_.size() || stop_()) return {};
    const long remaining = static_cast<long>(todo_.size() - next_);
    const long n = chunked ? std::clamp(remaining / (4 * threads_), 1L, static_cast<long>(kMaxChunk)) : 1;
    std::vector<long> out(todo_.begin() + static_cast<long>(next_), todo_.begin() + static_cast<long>(next_) + n);
    next_ += static_cast<size_t>(n);
    return out;
  }

 private:
  const std::vector<long>& todo_;
  const std::function<bool()>& stop_;
  const long threads_;
  std::mutex mutex_;
  size_t next_ = 0;
};

void Coordinate(const Session& s, const std::vector<long>& todo, const RunPoint& run, const RecordRow& record,
                const std::function<bool()>& stop, const DistributorOptions& o) {
  long remote_threads = 0;
  for (int r = 1; r < s.size(); ++r) {
    int threads = 0;
    MPI_Recv(&threads, 1, MPI_INT, r, kHello, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    remote_threads += threads;
  }
  // A failure (e.g. the results file cannot be written) stops the hand-out: every rank still
  // gets its empty assignment and ends, and the first error is rethrown after the joins.
  std::exception_ptr error;
  std::atomic<bool> failed{false};
  std::mutex record_mutex;  // guards record() and error
  auto fail = [&](std::exception_ptr e) {
    if (!error) error = e;
    failed = true;
  };
  const std::function<bool()> stop_or_failed = [&] { return failed.load() || stop(); };
  Dispenser dispenser(todo, stop_or_failed, remote_threads + o.rank0_threads);
  std::vector<std::thread> local;
  for (int t = 0; t < o.rank0_threads; ++t)
    local.emplace_back([&, t] {
      try {
        for (std::vector<long> next; !(next = dispenser.Next(false)).empty();) {
          const std::string row = run(next[0], t);
          if (row.empty()) continue;
          std::lock_guard<std::mutex> lock(record_mutex);
          if (!failed) record(row);
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(record_mutex);
        fail(std::current_exception());
      }
    });
  std::string buffer;
  while (remote_threads > 0) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, kRequest, MPI_COMM_WORLD, &flag, &status);
    if (!flag) {  // poll, rather than a blocking receive that would spin a core
      std::this_thread::sleep_for(std::chrono::microseconds(o.poll_interval_us));
      continue;
    }
    int bytes = 0;
    MPI_Get_count(&status, MPI_CHAR, &bytes);
    buffer.resize(static_cast<size_t>(bytes));
    MPI_Recv(buffer.data(), bytes, MPI_CHAR, status.MPI_SOURCE, kRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    const std::vector<long> next = dispenser.Next(true);
    MPI_Send(next.data(), static_cast<int>(next.size()), MPI_LONG, status.MPI_SOURCE, kAssign, MPI_COMM_WORLD);
    if (next.empty()) --remote_threads;
    std::lock_guard<std::mutex> lock(record_mutex);
    try {
      for (size_t start = 0, end; start < buffer.size() && !failed; start = end + 1) {
        end = buffer.find(kRowEnd, start);
        record(buffer.substr(start, end - start));
      }
    } catch (...) {
      fail(std::current_exception());
    }
  }
  for (auto& t : local) t.join();
  if (error) std::rethrow_exception(error);
}

void Work(const RunPoint& run, const DistributorOptions& o) {
  MPI_Send(&o.threads, 1, MPI_INT, 0, kHello, MPI_COMM_WORLD);
  std::mutex mpi_mutex;  // MPI_THREAD_SERIALIZED: one thread in MPI at a time
  auto exchange = [&](const std::string& rows) {
    std::lock_guard<std::mutex> lock(mpi_mutex);
    MPI_Send(rows.data(), static_cast<int>(rows.size()), MPI_CHAR, 0, kRequest, MPI_COMM_WORLD);
    MPI_Status status;
    MPI_Probe(0, kAssign, MPI_COMM_WORLD, &status);
    int count = 0;
    MPI_Get_count(&status, MPI_LONG, &count);
    std::vector<long> next(static_cast<size_t>(count));
    MPI_Recv(next.data(), count, MPI_LONG, 0, kAssign, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    return next;
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < o.threads; ++t)
    threads.emplace_back([&, t] {
      for (std::vector<long> next = exchange(""); !next.empty();) {
        std::string rows;
        for (long i : next)
          if (std::string row = run(i, t); !row.empty()) rows += row + kRowEnd;
        next = exchange(rows);
      }
    });
  for (auto& t : threads) t.join();
}

}  // namespace

Session::Session(int* argc, char*** argv) {
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (provided < MPI_THREAD_SERIALIZED) {
    if (rank_ == 0) std::fprintf(stderr, "ofbtune-mpi: the MPI library does not provide MPI_THREAD_SERIALIZED\n");
    MPI_Abort(MPI_COMM_WORLD, 70);
  }
}

namespace {
// Waits for a non-blocking collective, sleeping between tests: Open MPI's blocking collectives
// spin a core, and the workers wait in them while rank 0 alone checks the points (seconds at
// 1e5 points) and summarises at the end. 1 ms of latency on a one-off collective costs nothing.
void WaitIdle(MPI_Request* request) {
  for (int done = 0; MPI_Test(request, &done, MPI_STATUS_IGNORE), !done;)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
}
}  // namespace

Session::~Session() {
  MPI_Request request;
  MPI_Ibarrier(MPI_COMM_WORLD, &request);  // MPI_Finalize waits for every rank too, but spinning
  WaitIdle(&request);
  MPI_Finalize();
}

bool Session::AllOk(bool ok) const {
  int mine = ok ? 1 : 0, all = 0;
  MPI_Request request;
  MPI_Iallreduce(&mine, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD, &request);
  WaitIdle(&request);
  return all == 1;
}

std::string Session::Broadcast(const std::string& message) const {
  long long size = rank_ == 0 ? static_cast<long long>(message.size()) : 0;
  MPI_Request request;
  MPI_Ibcast(&size, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD, &request);
  WaitIdle(&request);
  std::string out = rank_ == 0 ? message : std::string(static_cast<size_t>(size), '\0');
  // In pieces of at most INT_MAX bytes (MPI's count is an int).
  for (long long start = 0; start < size; start += INT_MAX) {
    const int count = static_cast<int>(std::min<long long>(INT_MAX, size - start));
    MPI_Ibcast(out.data() + start, count, MPI_CHAR, 0, MPI_COMM_WORLD, &request);
    WaitIdle(&request);
  }
  return out;
}

void DistributorOptions::Validate() const {
  Require(threads >= 1 && threads <= 1024, "threads = " + std::to_string(threads) + " must be in 1..1024");
  Require(rank0_threads >= 0 && rank0_threads <= 1024, "rank0_threads = " + std::to_string(rank0_threads) + " must be in 0..1024");
  Require(poll_interval_us >= 1 && poll_interval_us <= 100000,
          "poll_interval_us = " + std::to_string(poll_interval_us) + " must be in 1..100000");
}

void Distribute(const Session& session, const std::vector<long>& todo, const RunPoint& run, const RecordRow& record,
                const std::function<bool()>& stop, const DistributorOptions& options) {
  options.Validate();
  DistributorOptions o = options;
  if (session.size() == 1 && o.rank0_threads == 0) o.rank0_threads = 1;  // nobody else would run the points
  std::exception_ptr error;
  try {
    if (session.rank() == 0)
      Coordinate(session, todo, run, record, stop, o);
    else
      Work(run, o);
  } catch (...) {
    error = std::current_exception();
  }
  MPI_Barrier(MPI_COMM_WORLD);  // every rank has stopped; then the error is this rank's to report
  if (error) std::rethrow_exception(error);
}

}  // namespace ofbtune::mpi
