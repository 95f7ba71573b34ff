#pragma once
// Running the points of a campaign: the result of one point, its results.csv row, and the
// thread runner (the MPI driver in ofbtune-mpi hands points to this same task function).
#include <atomic>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ofbtune/campaign/campaign.h"
#include "ofbtune/model/gains.h"

namespace ofbtune {

enum class PointStatus {
  kOk,        ///< "ok": the task ran; figures valid
  kDiverged,  ///< "diverged": a run diverged (simulate; tune: the tuned gains' final run)
  kNoResult,  ///< "no_result": tune found nothing to export (e.g. nothing certifiable)
  kFailed,    ///< "failed": the task threw (message says why); no figures
};
const char* ToString(PointStatus status);
PointStatus ParsePointStatus(const std::string& text, const std::string& where);

struct PointResult {
  PointStatus status = PointStatus::kOk;
  std::string message;
  std::map<std::string, double> figures;  ///< by column name (NAME or NAME_j)
  std::optional<Gains> gains;             ///< the point's gains (tuned, or the scenario's)
  double wall_time_s = 0.0;
  int rank = 0, thread = 0;
  /// The cancel flag stopped the task: the point is not finished (not recorded; runs on --resume).
  bool incomplete = false;
  /// The point's files (a tuned gains file, a worst case): path relative to the results folder
  /// and contents, written by the results' one writer (rank 0) before the point's row.
  std::vector<std::pair<std::string, std::string>> files;
};

/// The cells of the point's row in `columns` order (ResultColumns without check). A figure
/// the result lacks is empty; numbers are printed with 17 significant digits.
std::vector<std::string> ResultCells(const Campaign& campaign, const std::vector<std::string>& columns, const Point& point,
                                     const PointResult& result);

/// Runs a point; thread is 0-based within its rank. Must not throw (a failure is a status).
using PointTask = std::function<PointResult(const Point& point, int thread)>;

/// Runs `task` at `point` on `thread`: sets wall_time_s and thread, and turns an exception into
/// kFailed with its message (a failing point is recorded, not fatal). RunPoints runs each point
/// through it, and so does the MPI driver of `ofbtune-mpi`.
PointResult RunTimed(const PointTask& task, const Point& point, int thread);

struct RunnerOptions {
  /// Threads. Default 0 = the hardware's concurrency. Results do not depend on it.
  int threads = 0;
  /// Polled before each point; once true no new point starts (running ones finish). Default none.
  const std::atomic<bool>* cancel = nullptr;
  /// Throws InputError naming the field: threads in 0..1024.
  void Validate() const;
};

/// Runs `task` on every point of `todo` (dynamic: a free thread takes the next point) and hands
/// each result to `sink` (called under one lock, in finishing order). Wraps a throwing task into
/// kFailed with the exception's message.
void RunPoints(const std::vector<Point>& todo, const PointTask& task,
               const std::function<void(const Point&, PointResult&)>& sink, const RunnerOptions& options);

/// The stderr progress line: points done / total, rate, ETA, failures.
class ProgressMeter {
 public:
  explicit ProgressMeter(long total, long already_done);
  /// Counts one finished point; returns a line to print when one is due (every 2 s, and at the end).
  std::optional<std::string> Count(PointStatus status);
  std::string Line() const;

 private:
  long total_, done_, started_with_;
  long failed_ = 0, diverged_ = 0;
  double start_, last_print_;
};

}  // namespace ofbtune
