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
    origin_[i] = parent_turn.transpose() * ToEigen(tip.p);
    origin_rotation_t_[i] = (parent_turn.transpose() * R * Q).transpose();
    const KDL::RigidBodyInertia inertia = segment.getInertia();  // about the link origin, link frame
    body_[i].m = inertia.getMass();
    body_[i].h = Q.transpose() * (inertia.getMass() * ToEigen(inertia.getCOG()));
    const KDL::RotationalInertia I = inertia.getRotationalInertia();
    Mat Io;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Io(r, c) = I.data[3 * r + c];
    body_[i].I = Q.transpose() * Io * Q;
    parent_turn = Q;
  }
}

void ChainDynamics::SetPosition(const double* q) {
  const int n = n_;
  for (int i = 0; i < n; ++i) {
    // E = (P Rz(q))^T = Rz(q)^T P^T, Rz(q)^T = [c s 0; -s c 0; 0 0 1].
    const double c = std::cos(q[i]), s = std::sin(q[i]);
    const Mat& B = origin_rotation_t_[i];
    Mat& E = E_[i];
    E.row(0) = c * B.row(0) + s * B.row(1);
    E.row(1) = c * B.row(1) - s * B.row(0);
    E.row(2) = B.row(2);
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
    // F = I^c_i S_i with S_i = (e_z, 0): moment Io e_z, force e_z x h.
    const Vec& h = composite[i].h;
    Vec moment = composite[i].I.col(2), force(-h.y(), h.x(), 0.0);
    M_[i * n + i] = moment.z();
    for (int j = i; j > 0; --j) {
      // Force from link j's frame to its parent's: f_p = E^T f, n_p = E^T n + r x f_p.
      force = E_[j].transpose() * force;
      moment = E_[j].transpose() * moment + origin_[j].cross(force);
      M_[i * n + j - 1] = M_[(j - 1) * n + i] = moment.z();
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
    const Inertia& b = body_[i];
    const Vec L = b.I * w + b.h.cross(v), P = b.m * v - b.h.cross(w);
    moment[i] = b.I * dw + b.h.cross(dv) + w.cross(L) + v.cross(P);
    force[i] = b.m * dv - b.h.cross(dw) + w.cross(P);
  }
  for (int i = n - 1; i >= 0; --i) {
    bias[i] = moment[i].z();
    if (i == 0) break;
    const Vec f = E_[i].transpose() * force[i];
    force[i - 1] += f;
    moment[i - 1] += E_[i].transpose() * moment[i] + origin_[i].cross(f);
  }
}

}  // namespace ofbtune
