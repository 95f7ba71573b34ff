#include "ofbtune/model/detail/chain_dynamics.h"

#include <cassert>
#include <cmath>

namespace ofbtune {
namespace {

Eigen::Vector3d ToEigen(const KDL::Vector& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

ChainDynamics::ChainDynamics(const KDL::Chain& chain, const Eigen::Vector3d& gravity)
    : n_(static_cast<int>(chain.getNrOfSegments())), gravity_(gravity) {
  assert(n_ <= kMaxJoints);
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
    origin_[i] = ToEigen(tip.p);
    origin_rotation_t_[i] = R.transpose();
    axis_[i] = (R.transpose() * ToEigen(joint.JointAxis())).normalized();
    const KDL::RigidBodyInertia inertia = segment.getInertia();  // about the link origin, link frame
    body_[i].m = inertia.getMass();
    body_[i].h = inertia.getMass() * ToEigen(inertia.getCOG());
    const KDL::RotationalInertia I = inertia.getRotationalInertia();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) body_[i].I(r, c) = I.data[3 * r + c];
  }
}

void ChainDynamics::SetPosition(const double* q) {
  const int n = n_;
  for (int i = 0; i < n; ++i) {
    // E = (R_o Rot(a, q))^T, Rot(a, q)^T = c 1 - s [a]x + (1 - c) a a^T (Rodrigues).
    const double c = std::cos(q[i]), s = std::sin(q[i]);
    const Vec& a = axis_[i];
    Mat Rt = (1.0 - c) * a * a.transpose();
    Rt(0, 0) += c, Rt(1, 1) += c, Rt(2, 2) += c;
    Rt(0, 1) += s * a.z(), Rt(0, 2) -= s * a.y();
    Rt(1, 0) -= s * a.z(), Rt(1, 2) += s * a.x();
    Rt(2, 0) += s * a.y(), Rt(2, 1) -= s * a.x();
    E_[i].noalias() = Rt * origin_rotation_t_[i];
  }
  // Composite-rigid-body algorithm (Featherstone Table 6.2): the composite inertia of the links
  // i..n-1 about link i's origin, I^c_{i-1} += X_i^T I^c_i X_i, then M_ii = S_i^T I^c_i S_i and
  // the off-diagonal entries from I^c_i S_i carried towards the root as a force.
  std::array<Inertia, kMaxJoints> composite = body_;
  for (int i = n - 1; i > 0; --i) {
    const Inertia& child = composite[i];
    const Mat& E = E_[i];
    const Vec& r = origin_[i];
    const Vec h = E.transpose() * child.h;  // first moment about the child origin, parent axes
    // Parallel-axis shift from the child origin to the parent origin (r from the latter).
    Mat I = E.transpose() * child.I * E;
    const double shift = child.m * r.dot(r) + 2.0 * r.dot(h);
    I -= child.m * r * r.transpose() + r * h.transpose() + h * r.transpose();
    I(0, 0) += shift, I(1, 1) += shift, I(2, 2) += shift;
    Inertia& parent = composite[i - 1];
    parent.m += child.m;
    parent.h += h + child.m * r;
    parent.I += I;
  }
  for (int i = 0; i < n; ++i) {
    const Vec& a = axis_[i];
    // F = I^c_i S_i with S_i = (a, 0): moment Io a, force a x h.
    Vec moment = composite[i].I * a, force = a.cross(composite[i].h);
    M_[i * n + i] = a.dot(moment);
    for (int j = i; j > 0; --j) {
      // Force from link j's frame to its parent's: f_p = E^T f, n_p = E^T n + r x f_p.
      force = E_[j].transpose() * force;
      moment = E_[j].transpose() * moment + origin_[j].cross(force);
      M_[i * n + j - 1] = M_[(j - 1) * n + i] = axis_[j - 1].dot(moment);
    }
  }
}

void ChainDynamics::Bias(const double* qd, double* bias) const {
  // Recursive Newton-Euler (Featherstone Table 5.1) at qdd = 0, gravity as the base's
  // acceleration -g. Spatial motion (w, v) and force (n, f) at each link's origin, link axes.
  const int n = n_;
  std::array<Vec, kMaxJoints> moment, force;
  Vec w = Vec::Zero(), v = Vec::Zero(), dw = Vec::Zero(), dv = -gravity_;
  for (int i = 0; i < n; ++i) {
    const Mat& E = E_[i];
    const Vec& r = origin_[i];
    // X_i applied to the parent's velocity and acceleration, then the joint's S qd and v x S qd.
    v = E * (v + w.cross(r));
    dv = E * (dv + dw.cross(r));
    w = E * w;
    dw = E * dw;
    const Vec s = axis_[i] * qd[i];
    w += s;
    dw += w.cross(s);
    dv += v.cross(s);
    // f = I a + v x* (I v), I v = (Io w + h x v, m v - h x w).
    const Inertia& b = body_[i];
    const Vec L = b.I * w + b.h.cross(v), P = b.m * v - b.h.cross(w);
    moment[i] = b.I * dw + b.h.cross(dv) + w.cross(L) + v.cross(P);
    force[i] = b.m * dv - b.h.cross(dw) + w.cross(P);
  }
  for (int i = n - 1; i >= 0; --i) {
    bias[i] = axis_[i].dot(moment[i]);
    if (i == 0) break;
    const Vec f = E_[i].transpose() * force[i];
    force[i - 1] += f;
    moment[i - 1] += E_[i].transpose() * moment[i] + origin_[i].cross(f);
  }
}

}  // namespace ofbtune
