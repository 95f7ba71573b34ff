#include "ofbtune/closed_loop.h"

#include <algorithm>
#include <cmath>

#include "ofbtune/error.h"
#include "ofbtune/projection.h"

namespace ofbtune {

ClosedLoop::ClosedLoop(const Scenario& s)
    : n_(s.dof()), N_(s.observer.hidden_neurons), state_size_(7 * n_ + (N_ + 1) * n_ + 2 * n_ * N_),
      plant_(MakePlant(s.plant)), trajectory_(s.trajectory), delay_c_(s.delay_controller),
      delay_p_(s.delay_plant), sensor_(s.sensor, n_), alpha_(s.gains.alpha), k_(s.gains.k()),
      gamma_w_(s.gains.gamma_w), gamma_v1_(s.gains.gamma_v1), gamma_v2_(s.gains.gamma_v2),
      W_bar_(s.observer.weight_bound[0]), V1_bar_(s.observer.weight_bound[1]), V2_bar_(s.observer.weight_bound[2]),
      torque_limit_(s.plant.torque_limit), sigmoid_(s.observer.activation == "sigmoid"),
      divergence_bound_(s.divergence_bound), sigma_(N_ + 1), sigma_prime_(N_), b_(N_ + 1), a_(N_),
      y_w_((N_ + 1) * n_), y_v1_(n_ * N_), y_v2_(n_ * N_) {
  Require(n_ <= kMaxDof, "plant has " + std::to_string(n_) + " joints; at most " + std::to_string(kMaxDof) + " are supported");
  initial_state_.assign(state_size_, 0.0);
  double* y = initial_state_.data();
  for (int j = 0; j < n_; ++j) {
    y[q_at() + j] = s.plant.initial_position[j];
    y[qd_at() + j] = s.plant.initial_velocity[j];
    // design.md §1: xhat(0) = q(0), xhatdot(0) = 0 unless given
    y[xhat_at() + j] = s.observer.initial_position ? (*s.observer.initial_position)[j] : s.plant.initial_position[j];
    y[xhatdot_at() + j] = s.observer.initial_velocity ? (*s.observer.initial_velocity)[j] : 0.0;
  }
  // Filter (6): p(0) = (k + alpha) xtilde(0), nu(0) = 0; U(0) = 0; W(0) = 0.
  for (int j = 0; j < n_; ++j) y[p_at() + j] = (k_ + alpha_) * (y[q_at() + j] - y[xhat_at() + j]);
  // V1(0), V2(0): uniform in [-1, 1] from the seed (design.md §1) unless given.
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < N_; ++j) {
      y[V1_at() + i * N_ + j] = s.observer.initial_V1 ? (*s.observer.initial_V1)(i, j)
                                                      : 2.0 * HashedUnit(s.observer.seed, i * N_ + j, 1) - 1.0;
      y[V2_at() + i * N_ + j] = s.observer.initial_V2 ? (*s.observer.initial_V2)(i, j)
                                                      : 2.0 * HashedUnit(s.observer.seed, i * N_ + j, 2) - 1.0;
    }
}

void ClosedLoop::InitialState(double* y) const { std::copy(initial_state_.begin(), initial_state_.end(), y); }

void ClosedLoop::ComputeTimeTerms(double t, const InputHistory& history, TimeTerms* tt) const {
  tt->t = t;
  trajectory_.Evaluate(t, tt->x_d.data(), tt->xd_d.data(), nullptr);
  plant_->Disturbance(t, tt->tau_d.data());
  sensor_.Noise(t, tt->noise.data());
  tt->tau_c = delay_c_.Value(t);
  tt->tau_p = delay_p_.Value(t);
  tt->zero_delay_c = tt->tau_c <= 0.0;
  tt->zero_delay_p = tt->tau_p <= 0.0;
  // (5): e_z = U(t) - U(t - tau_c); observer input u_tau uses tau_u(t - tau_c)
  if (!tt->zero_delay_c) history.Read(t - tt->tau_c, tt->torque_c.data(), tt->U_c.data());
  if (!tt->zero_delay_p) history.Read(t - tt->tau_p, tt->torque_p.data(), nullptr);
}

void ClosedLoop::ComputeOutputTimeTerms(double t, const InputHistory& history, TimeTerms* tt) const {
  tt->t = t;
  trajectory_.Evaluate(t, tt->x_d.data(), tt->xd_d.data(), nullptr);
  sensor_.Noise(t, tt->noise.data());
  tt->tau_c = delay_c_.Value(t);
  tt->tau_p = delay_p_.Value(t);
  tt->zero_delay_c = tt->tau_c <= 0.0;
  tt->zero_delay_p = tt->tau_p <= 0.0;
  if (!tt->zero_delay_c) history.Read(t - tt->tau_c, nullptr, tt->U_c.data());  // (5)
}

void ClosedLoop::ControlLaw(const double* y, const TimeTerms& tt, double* qm, double* u, double* torque) const {
  const double* q = y + q_at();
  const double* xhat = y + xhat_at();
  const double* xhatdot = y + xhatdot_at();
  const double* U = y + U_at();
  sensor_.Measure(q, tt.noise.data(), qm);
  const double ka = k_ + alpha_;
  for (int j = 0; j < n_; ++j) {
    double e_hat = xhat[j] - tt.x_d[j];         // ê = x̂ − x_d
    double e_hat_dot = xhatdot[j] - tt.xd_d[j];  // ê̇ = x̂̇ − ẋ_d
    double e_z = tt.zero_delay_c ? 0.0 : U[j] - tt.U_c[j];  // (5)
    u[j] = -ka * (e_hat_dot + alpha_ * e_hat + e_z);        // (14)
  }
  // tau_u = M(q) u (design.md §1: the inertia is known), saturated per joint if a limit is set.
  double M[kMaxDof * kMaxDof];
  plant_->InertiaMatrix(qm, M);
  for (int i = 0; i < n_; ++i) {
    double s = 0.0;
    for (int j = 0; j < n_; ++j) s += M[i * n_ + j] * u[j];
    if (!torque_limit_.empty()) s = std::clamp(s, -torque_limit_[i], torque_limit_[i]);
    torque[i] = s;
  }
}

void ClosedLoop::Outputs(const double* y, const TimeTerms& tt, LoopOutputs* out) const {
  double qm[kMaxDof];
  ControlLaw(y, tt, qm, out->u.data(), out->torque.data());
}

void ClosedLoop::Derivative(const double* y, const TimeTerms& tt, double* dy, LoopOutputs* out) {
  const int n = n_, N = N_;
  const double* q = y + q_at();
  const double* qd = y + qd_at();
  const double* xhat = y + xhat_at();
  const double* xhatdot = y + xhatdot_at();
  const double* p = y + p_at();
  const double* nu = y + nu_at();
  const double* W = y + W_at();
  const double* V1 = y + V1_at();
  const double* V2 = y + V2_at();
  double qm[kMaxDof];
  double* u = out->u.data();
  double* torque = out->torque.data();
  ControlLaw(y, tt, qm, u, torque);
  const double ka = k_ + alpha_;

  // Plant: M q̈ + Vm q̇ + F q̇ + τd = τu(t − τp)
  double net[kMaxDof];
  for (int j = 0; j < n; ++j) net[j] = (tt.zero_delay_p ? torque[j] : tt.torque_p[j]) - tt.tau_d[j];
  for (int j = 0; j < n; ++j) dy[q_at() + j] = qd[j];
  plant_->Acceleration(q, qd, net, dy + qd_at());

  // u_τ = M(q)⁻¹ τu(t − τc) (design.md §1)
  double u_tau[kMaxDof];
  plant_->SolveInertia(qm, tt.zero_delay_c ? torque : tt.torque_c.data(), u_tau);

  // σ̂ = [1; σ(V̂1ᵀx̂ + V̂2ᵀx̂̇)], σ̂′ = diag(σ′) below a zero first row (design.md §1)
  sigma_[0] = 1.0;
  for (int h = 0; h < N; ++h) {
    double s = 0.0;
    for (int i = 0; i < n; ++i) s += V1[i * N + h] * xhat[i] + V2[i * N + h] * xhatdot[i];
    if (sigmoid_) {
      double g = 1.0 / (1.0 + std::exp(-s));
      sigma_[h + 1] = g;
      sigma_prime_[h] = g * (1.0 - g);
    } else {
      double g = std::tanh(s);
      sigma_[h + 1] = g;
      sigma_prime_[h] = 1.0 - g * g;
    }
  }

  double xtilde[kMaxDof], eta[kMaxDof], err[kMaxDof], w[kMaxDof];
  for (int j = 0; j < n; ++j) {
    xtilde[j] = qm[j] - xhat[j];        // x̃ = x − x̂ (3), from the measurement
    err[j] = qm[j] - tt.x_d[j];         // e = x − x_d (3)
    eta[j] = p[j] - ka * xtilde[j];     // η = p − (k+α)x̃ (6)
    w[j] = xtilde[j] + nu[j];           // x̃ + ν, the update-law error of (8)
  }
  for (int j = 0; j < n; ++j) {
    // (7): x̂̈ = Ŵᵀσ̂ + u_τ − (k+3α)η
    double wsig = 0.0;
    for (int h = 0; h <= N; ++h) wsig += W[h * n + j] * sigma_[h];
    dy[xhat_at() + j] = xhatdot[j];
    dy[xhatdot_at() + j] = wsig + u_tau[j] - (k_ + 3.0 * alpha_) * eta[j];
    // (6): ν̇ = p − αν − (k+α)x̃ ;  ṗ = −(k+2α)p − ν + ((k+α)²+1)x̃ + e
    dy[nu_at() + j] = p[j] - alpha_ * nu[j] - ka * xtilde[j];
    dy[p_at() + j] = -(k_ + 2.0 * alpha_) * p[j] - nu[j] + (ka * ka + 1.0) * xtilde[j] + err[j];
    dy[U_at() + j] = u[j];  // U̇ = u (design.md §1)
  }

  // (8): Ŵ̇ = Γw proj[σ̂ (x̃+ν)ᵀ]
  for (int h = 0; h <= N; ++h)
    for (int j = 0; j < n; ++j) y_w_[h * n + j] = sigma_[h] * w[j];
  ProjectedUpdate(W, y_w_.data(), N + 1, n, gamma_w_.data(), static_cast<int>(gamma_w_.size()), W_bar_, dy + W_at());
  // a = (x̃+ν)ᵀ Ŵᵀ σ̂′  (1 x N): b = Ŵ(x̃+ν) is (N+1), a_h = b_{h+1} σ′_h
  for (int h = 0; h <= N; ++h) {
    double s = 0.0;
    for (int j = 0; j < n; ++j) s += W[h * n + j] * w[j];
    b_[h] = s;
  }
  for (int h = 0; h < N; ++h) a_[h] = b_[h + 1] * sigma_prime_[h];
  // (8): V̂̇1 = Γv1 proj[x̂ a], V̂̇2 = Γv2 proj[x̂̇ a]
  for (int i = 0; i < n; ++i)
    for (int h = 0; h < N; ++h) {
      y_v1_[i * N + h] = xhat[i] * a_[h];
      y_v2_[i * N + h] = xhatdot[i] * a_[h];
    }
  ProjectedUpdate(V1, y_v1_.data(), n, N, gamma_v1_.data(), static_cast<int>(gamma_v1_.size()), V1_bar_, dy + V1_at());
  ProjectedUpdate(V2, y_v2_.data(), n, N, gamma_v2_.data(), static_cast<int>(gamma_v2_.size()), V2_bar_, dy + V2_at());
}

void ClosedLoop::ClampWeights(double* y) const {
  ClampToBall(y + W_at(), (N_ + 1) * n_, W_bar_);
  ClampToBall(y + V1_at(), n_ * N_, V1_bar_);
  ClampToBall(y + V2_at(), n_ * N_, V2_bar_);
}

bool ClosedLoop::WithinBounds(const double* y) const {
  for (int i = 0; i < state_size_; ++i)
    if (!std::isfinite(y[i])) return false;
  for (int i = 0; i < 4 * n_; ++i)
    if (std::abs(y[i]) > divergence_bound_) return false;
  return true;
}

}  // namespace ofbtune
