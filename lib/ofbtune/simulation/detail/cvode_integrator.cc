#include "ofbtune/simulation/detail/cvode_integrator.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace ofbtune {
namespace {

// Solves t - tau(t) = b for t (t - tau(t) is strictly increasing since tau_dot < 1).
double ArrivalTime(const DelayProfile& delay, double b, double phi1) {
  double lo = b, hi = b + phi1 + 1e-12;
  for (int it = 0; it < 80 && hi - lo > 1e-15; ++it) {
    double mid = 0.5 * (lo + hi);
    (mid - delay.Value(mid) < b ? lo : hi) = mid;
  }
  return hi;
}

struct CvodeWorkspace {
  SUNContext context = nullptr;
  N_Vector y = nullptr, dky = nullptr;
  void* memory = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver solver = nullptr;
  int size = 0;

  explicit CvodeWorkspace(int n) : size(n) {
    SUNContext_Create(nullptr, &context);
    y = N_VNew_Serial(n, context);
    dky = N_VNew_Serial(n, context);
    N_VConst(0.0, y);
    memory = CVodeCreate(CV_BDF, context);
    matrix = SUNDenseMatrix(n, n, context);
    solver = SUNLinSol_Dense(y, matrix, context);
  }
  ~CvodeWorkspace() {
    CVodeFree(&memory);
    SUNLinSolFree(solver);
    SUNMatDestroy(matrix);
    N_VDestroy(y);
    N_VDestroy(dky);
    SUNContext_Free(&context);
  }
  bool initialised = false;
};

struct RhsData {
  ClosedLoop* loop;
  const InputHistory* history;
  std::vector<double> clamped;  ///< the state with its weights on their projection balls
  long evaluations = 0;
};

// The right-hand side at the state with its weights clamped onto their balls (the weights the
// observer uses; the same safeguard as RK4's stages): CVODE's iterate may leave a ball by its
// integration error (rtol does not bound it: 1.4e-3 relative at rtol 1e-6 with Gamma 1e4), the
// network never sees that. A no-op while the weights are inside.
int Rhs(realtype t, N_Vector y, N_Vector dy, void* user) {
  auto* data = static_cast<RhsData*>(user);
  const double* y_in = N_VGetArrayPointer(y);
  std::copy(y_in, y_in + data->loop->state_size(), data->clamped.begin());
  WeightNorms norms;
  data->loop->ClampWeights(data->clamped.data(), &norms);
  TimeTerms tt;
  data->loop->ComputeTimeTerms(t, *data->history, &tt);
  LoopOutputs out;
  data->loop->Derivative(data->clamped.data(), tt, norms, N_VGetArrayPointer(dy), &out);
  ++data->evaluations;
  const double* d = N_VGetArrayPointer(dy);
  for (int i = 0; i < data->loop->state_size(); ++i)
    if (!std::isfinite(d[i])) return 1;  // recoverable: CVODE retries with a smaller step
  return 0;
}

void SilentErrors(int, const char*, const char*, char*, void*) {}

}  // namespace

std::vector<double> Breakpoints(const ClosedLoop& loop, double T) {
  std::vector<double> points;
  for (const DelayProfile* delay : {&loop.delay_c(), &loop.delay_p()}) {
    double phi1 = delay->MaxValue(T + 1.0);
    if (phi1 <= 0.0) continue;
    double b = 0.0;
    for (int level = 0; level < 3; ++level) {  // t - tau(t) = 0 and its first two descendants
      b = ArrivalTime(*delay, b, phi1);
      if (b >= T) break;
      points.push_back(b);
    }
    for (double kink : delay->Kinks(T)) points.push_back(kink);
  }
  for (double s : loop.sensor().Breakpoints(T)) points.push_back(s);
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end(), [](double a, double b) { return b - a < 1e-12; }),
               points.end());
  points.erase(std::remove_if(points.begin(), points.end(), [&](double p) { return p <= 1e-12 || p >= T - 1e-12; }),
               points.end());
  return points;
}

IntegrationResult IntegrateCvode(ClosedLoop& loop, double T, double max_step_s, double rtol, double atol,
                                 InputHistory& history, RunRecorder& recorder, RunMonitor& monitor) {
  IntegrationResult result;
  const int m = loop.state_size();
  thread_local std::unique_ptr<CvodeWorkspace> workspace;
  if (!workspace || workspace->size != m) workspace = std::make_unique<CvodeWorkspace>(m);
  CvodeWorkspace& ws = *workspace;
  RhsData data{&loop, &history, std::vector<double>(m)};

  double* y = N_VGetArrayPointer(ws.y);
  loop.InitialState(y);
  {
    TimeTerms tt;
    loop.ComputeTimeTerms(0.0, history, &tt);
    LoopOutputs out;
    loop.Outputs(y, tt, &out);
    history.Push(0.0, out.torque.data(), y + loop.U_at());
  }
  auto fail = [&](const std::string& what, int flag) {
    result.status = SimulationStatus::kIntegratorFailed;
    result.message = "CVODE " + what + " failed (flag " + std::to_string(flag) + ")";
    return result;
  };
  int flag = ws.initialised ? CVodeReInit(ws.memory, 0.0, ws.y) : CVodeInit(ws.memory, Rhs, 0.0, ws.y);
  if (flag != CV_SUCCESS) return fail("initialisation", flag);
  if (!ws.initialised) {
    CVodeSetErrHandlerFn(ws.memory, SilentErrors, nullptr);
    flag = CVodeSetLinearSolver(ws.memory, ws.solver, ws.matrix);
    if (flag != CV_SUCCESS) return fail("linear solver setup", flag);
    ws.initialised = true;
  }
  CVodeSetUserData(ws.memory, &data);
  CVodeSStolerances(ws.memory, rtol, atol);
  CVodeSetMaxStep(ws.memory, max_step_s);
  CVodeSetMaxNumSteps(ws.memory, 1000000);

  std::vector<double> stops = Breakpoints(loop, T);
  stops.push_back(T);
  size_t next_stop = 0;
  CVodeSetStopTime(ws.memory, stops[next_stop]);
  // ~100 steps per ms of a 20 s run, or 10 x the steps at the max step of a longer (accepted)
  // run: beyond, report instead of crawling on.
  const long step_limit = static_cast<long>(std::max(2e6, 10.0 * T / max_step_s));
  double t = 0.0;
  while (t < T) {
    realtype t_reached = 0.0;
    flag = CVode(ws.memory, T, ws.y, &t_reached, CV_ONE_STEP);
    if (flag < 0) {
      result.rhs_evaluations = data.evaluations;
      if (!loop.WithinBounds(y)) {
        result.status = SimulationStatus::kDiverged;
        result.diverged_at_s = t;
        result.message = "state diverged near t = " + std::to_string(t) + " s (CVODE flag " + std::to_string(flag) + ")";
        return result;
      }
      return fail("step at t = " + std::to_string(t) + " s", flag);
    }
    t = t_reached;
    ++result.steps;
    // Every output (the weight norms, samples, history, a restart) is of the clamped state, the
    // one Rhs above evaluates: in CV_ONE_STEP mode ws.y is CVODE's output copy, not its history.
    WeightNorms norms;
    loop.ClampWeights(y, &norms);
    recorder.Step(norms);
    if (!loop.WithinBounds(y)) {
      result.status = SimulationStatus::kDiverged;
      result.diverged_at_s = t;
      result.message = "state left the divergence bound or became non-finite at t = " + std::to_string(t) + " s";
      result.rhs_evaluations = data.evaluations;
      return result;
    }
    if (std::string why = loop.JointLimitViolation(y, t); !why.empty()) {
      result.status = SimulationStatus::kDiverged;
      result.diverged_at_s = t;
      result.message = why;
      result.rhs_evaluations = data.evaluations;
      return result;
    }
    {
      TimeTerms tt;
      loop.ComputeTimeTerms(t, history, &tt);
      LoopOutputs out;
      loop.Outputs(y, tt, &out);
      history.Push(t, out.torque.data(), y + loop.U_at());
    }
    while (recorder.pending() && recorder.next_time() <= t + 1e-12) {
      double ts = std::min(recorder.next_time(), t);
      if (CVodeGetDky(ws.memory, ts, 0, ws.dky) != CV_SUCCESS) N_VScale(1.0, ws.y, ws.dky);
      loop.ClampWeights(N_VGetArrayPointer(ws.dky));
      recorder.Record(N_VGetArrayPointer(ws.dky), history);
    }
    if (flag == CV_TSTOP_RETURN && next_stop + 1 < stops.size()) {
      // Restart at a breakpoint so that no multistep history straddles the discontinuity.
      CVodeReInit(ws.memory, t, ws.y);
      CVodeSetStopTime(ws.memory, stops[++next_stop]);
    }
    if (monitor.ShouldStop(t)) {
      result.status = SimulationStatus::kInterrupted;
      result.message = "interrupted at t = " + std::to_string(t) + " s";
      result.rhs_evaluations = data.evaluations;
      return result;
    }
    if (result.steps > step_limit) return fail("step budget (" + std::to_string(step_limit) + " steps)", -1);
  }
  result.rhs_evaluations = data.evaluations;
  return result;
}

}  // namespace ofbtune
