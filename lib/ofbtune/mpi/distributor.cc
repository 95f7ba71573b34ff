#include "ofbtune/mpi/distributor.h"

#include <mpi.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "ofbtune/error.h"

namespace ofbtune::mpi {
namespace {

// Messages: a worker thread sends kRequest (payload: the row of the point it finished, or empty)
// and waits for kAssign (payload: the next index, or -1 = stop). A worker rank first sends kHello
// with its thread count.
constexpr int kHello = 1, kRequest = 2, kAssign = 3;

void SendIndex(long index, int to) { MPI_Send(&index, 1, MPI_LONG, to, kAssign, MPI_COMM_WORLD); }

// A local dispenser of rank 0's todo list, shared by its threads and the remote requests.
class Dispenser {
 public:
  Dispenser(const std::vector<long>& todo, const std::function<bool()>& stop) : todo_(todo), stop_(stop) {}
  long Next() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (next_ >= todo_.size() || stop_()) return -1;
    return todo_[next_++];
  }

 private:
  const std::vector<long>& todo_;
  const std::function<bool()>& stop_;
  std::mutex mutex_;
  size_t next_ = 0;
};

void Coordinate(const Session& s, const std::vector<long>& todo, const RunPoint& run, const RecordRow& record,
                const std::function<bool()>& stop, const DistributorOptions& o) {
  Dispenser dispenser(todo, stop);
  std::mutex record_mutex;
  std::vector<std::thread> local;
  for (int t = 0; t < o.rank0_threads; ++t)
    local.emplace_back([&, t] {
      for (long i; (i = dispenser.Next()) >= 0;) {
        const std::string row = run(i, t);
        if (row.empty()) continue;
        std::lock_guard<std::mutex> lock(record_mutex);
        record(row);
      }
    });
  long remote_threads = 0;
  for (int r = 1; r < s.size(); ++r) {
    int threads = 0;
    MPI_Recv(&threads, 1, MPI_INT, r, kHello, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    remote_threads += threads;
  }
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
    const long next = dispenser.Next();
    SendIndex(next, status.MPI_SOURCE);
    if (next < 0) --remote_threads;
    if (!buffer.empty()) {
      std::lock_guard<std::mutex> lock(record_mutex);
      record(buffer);
    }
  }
  for (auto& t : local) t.join();
}

void Work(const RunPoint& run, const DistributorOptions& o) {
  MPI_Send(&o.threads, 1, MPI_INT, 0, kHello, MPI_COMM_WORLD);
  std::mutex mpi_mutex;  // MPI_THREAD_SERIALIZED: one thread in MPI at a time
  auto exchange = [&](const std::string& row) {
    std::lock_guard<std::mutex> lock(mpi_mutex);
    MPI_Send(row.data(), static_cast<int>(row.size()), MPI_CHAR, 0, kRequest, MPI_COMM_WORLD);
    long index = -1;
    MPI_Recv(&index, 1, MPI_LONG, 0, kAssign, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    return index;
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < o.threads; ++t)
    threads.emplace_back([&, t] {
      for (long i = exchange(""); i >= 0;) i = exchange(run(i, t));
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

Session::~Session() { MPI_Finalize(); }

bool Session::AllOk(bool ok) const {
  int mine = ok ? 1 : 0, all = 0;
  MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  return all == 1;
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
  if (session.rank() == 0)
    Coordinate(session, todo, run, record, stop, o);
  else
    Work(run, o);
  MPI_Barrier(MPI_COMM_WORLD);
}

}  // namespace ofbtune::mpi
