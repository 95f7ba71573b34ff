#include "ofbtune/model/detail/chain_dynamics.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "ofbtune/model/detail/sincos.h"

namespace ofbtune {
namespace {

using Vec = Eigen::Vector3d;
using RowMat = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

Vec ToEigen(const KDL::Vector& v) { return {v.x(), v.y(), v.z()}; }

// Entry (a, b) of a symmetric 3 x 3 matrix stored as (xx, yy, zz, xy, xz, yz) (Inertia::I).
constexpr int kSym[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}};

// I w for a symmetric I stored as (xx, yy, zz, xy, xz, yz).
Vec Times(const double* I, const Vec& w) {
  return {I[0] * w.x() + I[3] * w.y() + I[4] * w.z(), I[3] * w.x() + I[1] * w.y() + I[5] * w.z(),
          I[4] * w.x() + I[5] * w.y() + I[2] * w.z()};
}

// Composite-rigid-body algorithm (Featherstone Table 6.2) over links whose poses E[i] (link <-
// parent, row-major) and origins r[i] (in the parent's frame) are given: the composite inertia
// of the links i..n-1 about link i's origin, I^c_{i-1} += X_i^T I^c_i X_i, then M_ii =
// S_i^T I^c_i S_i and the off-diagonal entries from I^c_i S_i carried towards the root as a
// force. M is n x n row-major. S is double, or Double2 for two chains of one geometry at once.
template <class S>
void CompositeRigidBody(int n, const std::array<S, 9>* E, const std::array<S, 3>* r,
                        const ChainDynamics::Inertia<S>* body, S* M) {
  std::array<ChainDynamics::Inertia<S>, ChainDynamics::kMaxJoints> composite;
  std::copy(body, body + n, composite.begin());
  for (int i = n - 1; i > 0; --i) {
    const ChainDynamics::Inertia<S>& child = composite[i];
    ChainDynamics::Inertia<S>& parent = composite[i - 1];
    const S* e = E[i].data();  // e[3 * row + col]
    const S* o = r[i].data();
    // The child's first moment and rotational inertia in parent axes: E^T h and E^T I E = E^T A
    // with A = I E (symmetric: the upper triangle).
    S h[3], A[3][3];
    for (int a = 0; a < 3; ++a) h[a] = e[a] * child.h[0] + e[3 + a] * child.h[1] + e[6 + a] * child.h[2];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        A[a][b] = child.I[kSym[a][0]] * e[b] + child.I[kSym[a][1]] * e[3 + b] + child.I[kSym[a][2]] * e[6 + b];
    // Parallel-axis shift from the child origin to the parent origin (r from the latter):
    // + (m r.r + 2 r.h) 1 - m r r^T - r h^T - h r^T.
    const S shift = child.m * (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]) + 2.0 * (o[0] * h[0] + o[1] * h[1] + o[2] * h[2]);
    for (int a = 0; a < 3; ++a)
      for (int b = a; b < 3; ++b) {
        S v = e[a] * A[0][b] + e[3 + a] * A[1][b] + e[6 + a] * A[2][b];
        v -= child.m * (o[a] * o[b]) + o[a] * h[b] + h[a] * o[b];
        if (a == b) v += shift;
        parent.I[kSym[a][b]] += v;
      }
    parent.m += child.m;
    for (int a = 0; a < 3; ++a) parent.h[a] += h[a] + child.m * o[a];
  }
  for (int i = 0; i < n; ++i) {
    // F = I^c_i S_i with S_i = (e_z, 0): moment I e_z, force e_z x h.
    const ChainDynamics::Inertia<S>& c = composite[i];
    S moment[3] = {c.I[4], c.I[5], c.I[2]}, force[3] = {-c.h[1], c.h[0], S{}};
    M[i * n + i] = moment[2];
    for (int j = i; j > 0; --j) {
      // Force from link j's frame to its parent's: f_p = E^T f, n_p = E^T n + r x f_p.
      const S* e = E[j].data();
      const S* o = r[j].data();
      S f[3], m[3];
      for (int a = 0; a < 3; ++a) {
        f[a] = e[a] * force[0] + e[3 + a] * force[1] + e[6 + a] * force[2];
        m[a] = e[a] * moment[0] + e[3 + a] * moment[1] + e[6 + a] * moment[2];
      }
      moment[0] = m[0] + (o[1] * f[2] - o[2] * f[1]);
      moment[1] = m[1] + (o[2] * f[0] - o[0] * f[2]);
      moment[2] = m[2] + (o[0] * f[1] - o[1] * f[0]);
      for (int a = 0; a < 3; ++a) force[a] = f[a];
      M[i * n + j - 1] = M[(j - 1) * n + i] = moment[2];
    }
  }
}

}  // namespace

ChainDynamics::ChainDynamics(const KDL::Chain& chain, const Eigen::Vector3d& gravity)
    : n_(static_cast<int>(chain.getNrOfSegments())), gravity_(gravity) {
  assert(n_ <= kMaxJoints);
  using Vec = Eigen::Vector3d;
  using Mat = Eigen::Matrix3d;
  Mat parent_turn = Mat::Identity();  // Q of the parent (the root frame has none)
  for (int i = 0; i < n_; ++i) {
    const KDL::Segment& segment = chain.getSegment(i);
    const KDL::Joint& joint = segment.getJoint();
    assert(joint.getType() == KDL::Joint::RotAxis);
    // Segment::pose(q) = [Rot(axis_parent, q), joint origin] * f_tip; the link frame at q = 0 is
    // getFrameToTip() = [R_o, p_o]. The URDF reader puts the joint origin at p_o (the axis passes
    // through the link frame's origin), so the link frame at q is [R_o Rot(a, q), p_o] with
    // a = R_o^T axis_parent.
    const KDL::Frame tip = segment.getFrameToTip();
    assert((tip.p - joint.JointOrigin()).Norm() <= 1e-12 * (1.0 + tip.p.Norm()));
    Mat R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = tip.M(r, c);
    const Vec a = (R.transpose() * ToEigen(joint.JointAxis())).normalized();
    // The z-axis frame: the link frame turned by Q with Q e_z = a (Q = 1 exactly when a = e_z).
    // Rot(a, q) Q = Q Rz(q), so parent' <- link' at q is P Rz(q) with P = Q_parent^T R_o Q.
    const Mat Q = Eigen::Quaterniond::FromTwoVectors(Vec::UnitZ(), a).toRotationMatrix();
    const Vec origin = parent_turn.transpose() * ToEigen(tip.p);
    const Mat turn_t = (parent_turn.transpose() * R * Q).transpose();
    for (int a = 0; a < 3; ++a) {
      origin_[i][a] = origin[a];
      for (int b = 0; b < 3; ++b) origin_rotation_t_[i][3 * a + b] = turn_t(a, b);
    }
    const KDL::RigidBodyInertia inertia = segment.getInertia();  // about the link origin, link frame
    body_[i].m = inertia.getMass();
    const Vec h = Q.transpose() * (inertia.getMass() * ToEigen(inertia.getCOG()));
    for (int a = 0; a < 3; ++a) body_[i].h[a] = h[a];
    const KDL::RotationalInertia I = inertia.getRotationalInertia();
    Mat Io;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Io(r, c) = I.data[3 * r + c];
    const Mat Iz = Q.transpose() * Io * Q;
    for (int a = 0; a < 3; ++a)
      for (int b = a; b < 3; ++b) body_[i].I[kSym[a][b]] = Iz(a, b);
    parent_turn = Q;
  }
}

void ChainDynamics::SetRotations(const double* q) {
  for (int i = 0; i < n_; ++i) {
    // E = (P Rz(q))^T = Rz(q)^T P^T, Rz(q)^T = [c s 0; -s c 0; 0 0 1].
    double s, c;
    SinCos(q[i], &s, &c);
    const double* B = origin_rotation_t_[i].data();
    double* E = E_[i].data();
    for (int k = 0; k < 3; ++k) {
      E[k] = c * B[k] + s * B[3 + k];
      E[3 + k] = c * B[3 + k] - s * B[k];
      E[6 + k] = B[6 + k];
    }
  }
}

void ChainDynamics::SetPosition(const double* q) {
  SetRotations(q);
  CompositeRigidBody(n_, E_.data(), origin_.data(), body_.data(), M_.data());
}

bool ChainDynamics::SameGeometry(const ChainDynamics& a, const ChainDynamics& b) {
  if (a.n_ != b.n_) return false;
  for (int i = 0; i < a.n_; ++i)
    if (a.origin_[i] != b.origin_[i] || a.origin_rotation_t_[i] != b.origin_rotation_t_[i]) return false;
  return true;
}

void ChainDynamics::Bias(const double* qd, double* bias) const {
  // Recursive Newton-Euler (Featherstone Table 5.1) at qdd = 0, gravity as the base's
  // acceleration -g. Spatial motion (w, v) and force (n, f) at each link's origin, link axes.
  const int n = n_;
  std::array<Vec, kMaxJoints> moment, force;
  Vec w = Vec::Zero(), v = Vec::Zero(), dw = Vec::Zero(), dv = -gravity_;
  for (int i = 0; i < n; ++i) {
    const Eigen::Map<const RowMat> E(E_[i].data());
    const Eigen::Map<const Vec> r(origin_[i].data());
    // X_i applied to the parent's velocity and acceleration, then the joint's S qd = (e_z qd, 0)
    // and v x S qd: w += e_z qd, dw += w x e_z qd, dv += v x e_z qd.
    v = E * (v + w.cross(r));
    dv = E * (dv + dw.cross(r));
    w = E * w;
    dw = E * dw;
    w.z() += qd[i];
    dw += Vec(w.y() * qd[i], -w.x() * qd[i], 0.0);
    dv += Vec(v.y() * qd[i], -v.x() * qd[i], 0.0);
    // f = I a + v x* (I v), I v = (Io w + h x v, m v - h x w).
    const Inertia<double>& b = body_[i];
    const Eigen::Map<const Vec> h(b.h);
    const Vec L = Times(b.I, w) + h.cross(v), P = b.m * v - h.cross(w);
    moment[i] = Times(b.I, dw) + h.cross(dv) + w.cross(L) + v.cross(P);
    force[i] = b.m * dv - h.cross(dw) + w.cross(P);
  }
  for (int i = n - 1; i >= 0; --i) {
    bias[i] = moment[i].z();
    if (i == 0) break;
    const Eigen::Map<const RowMat> E(E_[i].data());
    const Vec f = E.transpose() * force[i];
    force[i - 1] += f;
    moment[i - 1] += E.transpose() * moment[i] + Eigen::Map<const Vec>(origin_[i].data()).cross(f);
  }
}

ChainDynamicsPair::ChainDynamicsPair(ChainDynamics& a, ChainDynamics& b) : a_(a), b_(b) {
  assert(ChainDynamics::SameGeometry(a, b));
  for (int i = 0; i < a.n_; ++i) {
    const ChainDynamics::Inertia<double>&x = a.body_[i], &y = b.body_[i];
    body_[i].m = Double2{x.m, y.m};
    for (int k = 0; k < 3; ++k) body_[i].h[k] = Double2{x.h[k], y.h[k]};
    for (int k = 0; k < 6; ++k) body_[i].I[k] = Double2{x.I[k], y.I[k]};
    for (int k = 0; k < 3; ++k) origin_[i][k] = Double2{a.origin_[i][k], a.origin_[i][k]};
  }
}

void ChainDynamicsPair::SetPosition(const double* q) {
  const int n = a_.n_;
  a_.SetRotations(q);
  std::copy(a_.E_.begin(), a_.E_.begin() + n, b_.E_.begin());  // b's bias needs the poses too
  std::array<std::array<Double2, 9>, ChainDynamics::kMaxJoints> E;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 9; ++k) E[i][k] = Double2{a_.E_[i][k], a_.E_[i][k]};
  Double2 M[ChainDynamics::kMaxJoints * ChainDynamics::kMaxJoints];
  CompositeRigidBody(n, E.data(), origin_.data(), body_.data(), M);
  for (int k = 0; k < n * n; ++k) a_.M_[k] = M[k][0], b_.M_[k] = M[k][1];
}

}  // namespace ofbtune
