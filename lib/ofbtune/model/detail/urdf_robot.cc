#include "ofbtune/model/detail/urdf_robot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>

#include <Eigen/Eigenvalues>
#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "ofbtune/error.h"

namespace ofbtune {
namespace {

// urdfdom reports its errors through console_bridge (to stderr by default): collected instead,
// for the InputError. The handler is global, so parses are serialised.
class CollectingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && messages.size() < 3)
      messages += (messages.empty() ? "" : "; ") + text;
  }
  std::string messages;
};

// The offset of the first byte where `text` is not UTF-8 (RFC 3629: no overlong forms, no
// surrogates, nothing above U+10FFFF), a NUL counting as not; npos if it all is.
size_t FirstNonUtf8(const std::string& text) {
  size_t i = 0;
  while (i < text.size()) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x01 && c <= 0x7f) {
      ++i;
      continue;
    }
    size_t length = 0;
    unsigned char lo = 0x80, hi = 0xbf;  // the range of the second byte
    if (c >= 0xc2 && c <= 0xdf) {
      length = 2;
    } else if (c >= 0xe0 && c <= 0xef) {
      length = 3;
      lo = c == 0xe0 ? 0xa0 : lo;
      hi = c == 0xed ? 0x9f : hi;
    } else if (c >= 0xf0 && c <= 0xf4) {
      length = 4;
      lo = c == 0xf0 ? 0x90 : lo;
      hi = c == 0xf4 ? 0x8f : hi;
    } else {
      return i;
    }
    if (i + length > text.size()) return i;
    for (size_t k = 1; k < length; ++k) {
      const unsigned char b = static_cast<unsigned char>(text[i + k]);
      if (b < (k == 1 ? lo : 0x80) || b > (k == 1 ? hi : 0xbf)) return i;
    }
    i += length;
  }
  return std::string::npos;
}

// tinyxml (under urdfdom) steps over a UTF-8 character by its lead byte's length, past the
// terminating NUL when the character is cut short, and stops at an embedded NUL: so the text
// must be UTF-8 without NUL bytes before it parses.
void RequireUtf8(const std::string& xml, const std::string& file) {
  const size_t at = FirstNonUtf8(xml);
  if (at == std::string::npos) return;
  char byte[8];
  std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned>(static_cast<unsigned char>(xml[at])));
  const auto line = 1 + std::count(xml.begin(), xml.begin() + static_cast<std::ptrdiff_t>(at), '\n');
  throw InputError(file + ": line " + std::to_string(line) + ": byte " + byte +
                   " is not UTF-8 (a URDF file must be UTF-8 text without NUL bytes)");
}

urdf::ModelInterfaceSharedPtr ParseUrdfText(const std::string& xml, const std::string& file) {
  RequireUtf8(xml, file);
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  CollectingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    handler.messages += (handler.messages.empty() ? "" : "; ") + std::string(e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  // The chain is walked upwards (parent_joint, getLink) only. Dropping the downward pointers
  // also frees a model whose links form a loop (urdfdom accepts a joint that is its own parent:
  // the link then owns itself through child_links, and would leak).
  if (model)
    for (auto& [name, link] : model->links_) {
      link->child_links.clear();
      link->child_joints.clear();
    }
  Require(model != nullptr, file + ": not a valid URDF (" +
                                (handler.messages.empty() ? std::string("urdfdom gave no reason") : handler.messages) + ")");
  return model;
}

KDL::Frame ToKdl(const urdf::Pose& p) {
  return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
                    KDL::Vector(p.position.x, p.position.y, p.position.z));
}

Eigen::Matrix3d Rotation(const KDL::Frame& f) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = f.M(i, j);
  return r;
}

Eigen::Vector3d Apply(const KDL::Frame& f, const Eigen::Vector3d& p) {
  KDL::Vector v = f * KDL::Vector(p.x(), p.y(), p.z());
  return {v.x(), v.y(), v.z()};
}

// A rigid body: mass, centre of mass and inertia about it, in one frame.
struct Body {
  double m = 0.0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  Eigen::Matrix3d Ic = Eigen::Matrix3d::Zero();
};

// Parallel-axis theorem: I_o = I_c + m (|d|^2 E - d d^T).
Eigen::Matrix3d Shifted(const Body& b, const Eigen::Vector3d& point) {
  Eigen::Vector3d d = b.c - point;
  return b.Ic + b.m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
}

Body Combined(const Body& a, const Body& b) {
  Body r;
  r.m = a.m + b.m;
  if (r.m <= 0.0) return r;
  r.c = (a.m * a.c + b.m * b.c) / r.m;
  r.Ic = Shifted(a, r.c) + Shifted(b, r.c);
  return r;
}

void CheckTensor(const Eigen::Matrix3d& I, const std::string& where);

// The link's <inertial> in its own frame, checked: mass >= 0, and a zero tensor (a point mass)
// or a positive-definite one whose principal moments satisfy the triangle inequality.
Body InertialOf(const urdf::Link& link, const std::string& file) {
  Body b;
  if (!link.inertial) return b;
  const urdf::Inertial& in = *link.inertial;
  const std::string where = file + ": link '" + link.name + "' <inertial>: ";
  Require(std::isfinite(in.mass) && in.mass >= 0.0, where + "mass = " + FormatNumber(in.mass) + " must be >= 0");
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  Require(I.allFinite(), where + "the inertia tensor must hold finite numbers");
  if (in.mass == 0.0) {
    Require(I.isZero(0.0), where + "mass 0 with a nonzero inertia tensor: give the link a mass or drop the tensor");
    return b;
  }
  if (!I.isZero(0.0)) CheckTensor(I, where);  // a zero tensor is a point mass
  const KDL::Frame frame = ToKdl(in.origin);
  const Eigen::Matrix3d R = Rotation(frame);
  b.m = in.mass;
  b.c = Apply(frame, Eigen::Vector3d::Zero());
  b.Ic = R * I * R.transpose();
  return b;
}

// A rigid body's inertia tensor: positive definite, principal moments within the triangle
// inequality.
void CheckTensor(const Eigen::Matrix3d& I, const std::string& where) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
  Eigen::Vector3d l = eig.eigenvalues();  // ascending
  Require(l(0) > 0.0, where + "the inertia tensor is not positive definite (principal moments " + FormatNumber(l(0)) +
                          ", " + FormatNumber(l(1)) + ", " + FormatNumber(l(2)) + "; all must be > 0)");
  Require(l(0) + l(1) >= l(2) * (1.0 - 1e-9),
          where + "the principal moments " + FormatNumber(l(0)) + ", " + FormatNumber(l(1)) + ", " + FormatNumber(l(2)) +
              " violate the triangle inequality (I1 + I2 >= I3) that every rigid body satisfies");
}

const char* TypeName(int type) {
  switch (type) {
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    default: return "unknown";
  }
}

// The joints from root_link to tip_link, root first.
std::vector<urdf::JointConstSharedPtr> JointPath(const urdf::ModelInterface& model, const std::string& file,
                                                 const std::string& root_link, const std::string& tip_link) {
  std::string names;
  for (const auto& [name, link] : model.links_) names += (names.empty() ? "" : ", ") + name;
  for (const std::string* name : {&root_link, &tip_link})
    Require(model.getLink(*name) != nullptr,
            file + ": no link '" + *name + "' (its links: " + names.substr(0, 400) + ")");
  std::vector<urdf::JointConstSharedPtr> path;
  urdf::LinkConstSharedPtr link = model.getLink(tip_link);
  while (link->name != root_link) {
    Require(link->parent_joint != nullptr, file + ": link '" + root_link + "' is not an ancestor of link '" + tip_link +
                                               "': there is no serial chain from root_link to tip_link");
    // urdfdom accepts a joint whose parent is its child (a loop): the walk would never end.
    Require(path.size() < model.links_.size(),
            file + ": the links above '" + tip_link + "' form a loop (joint '" + link->parent_joint->name + "')");
    path.insert(path.begin(), link->parent_joint);
    link = model.getLink(link->parent_joint->parent_link_name);
  }
  Require(!path.empty(), file + ": root_link and tip_link are the same link '" + root_link + "': the chain has no joint");
  return path;
}

}  // namespace

UrdfRobot ReadUrdfRobot(const std::string& xml, const std::string& file, const std::string& root_link,
                        const std::string& tip_link, int max_joints) {
  urdf::ModelInterfaceSharedPtr model = ParseUrdfText(xml, file);
  UrdfRobot robot;
  robot.file = file;
  robot.root_link = root_link;
  robot.tip_link = tip_link;
  KDL::Frame pending = KDL::Frame::Identity();  // the frame reached through fixed joints
  Body body;                                    // of the current moving link, in its frame
  for (const auto& joint : JointPath(*model, file, root_link, tip_link)) {
    const std::string where = file + ": joint '" + joint->name + "'";
    const KDL::Frame frame = pending * ToKdl(joint->parent_to_joint_origin_transform);
    const urdf::Link& child = *model->getLink(joint->child_link_name);
    if (joint->type == urdf::Joint::FIXED) {
      Body b = InertialOf(child, file);
      b.c = Apply(frame, b.c);
      b.Ic = Rotation(frame) * b.Ic * Rotation(frame).transpose();
      if (!robot.links.empty()) body = Combined(body, b);  // links fixed to the root are the base
      pending = frame;
      continue;
    }
    Require(joint->type == urdf::Joint::REVOLUTE || joint->type == urdf::Joint::CONTINUOUS,
            where + " is " + TypeName(joint->type) +
                ": the urdf plant model supports revolute and continuous joints only (and fixed ones, folded in)");
    if (!robot.links.empty()) {
      robot.links.back().mass_kg = body.m;
      robot.links.back().com_m = body.c;
      robot.links.back().inertia_com = body.Ic;
    }
    UrdfLink link;
    link.joint_name = joint->name;
    link.link_name = child.name;
    link.origin = frame;
    link.axis = KDL::Vector(joint->axis.x, joint->axis.y, joint->axis.z);
    const double norm = link.axis.Norm();
    Require(std::isfinite(norm) && norm > 1e-9, where + " has a zero <axis>");
    link.axis = link.axis / norm;
    if (joint->dynamics) {
      link.damping = joint->dynamics->damping;
      link.friction = joint->dynamics->friction;
      Require(std::isfinite(link.damping) && link.damping >= 0.0 && std::isfinite(link.friction) && link.friction >= 0.0,
              where + " <dynamics damping, friction> must be finite and >= 0");
    }
    if (joint->limits) {
      link.effort_Nm = joint->limits->effort;
      Require(std::isfinite(link.effort_Nm) && link.effort_Nm >= 0.0, where + " <limit effort> must be finite and >= 0");
      link.velocity_rad_s = joint->limits->velocity;
      Require(std::isfinite(link.velocity_rad_s) && link.velocity_rad_s >= 0.0,
              where + " <limit velocity = " + FormatNumber(link.velocity_rad_s) + "> must be finite and >= 0 (0 = none)");
    }
    if (joint->type == urdf::Joint::REVOLUTE) {
      Require(joint->limits != nullptr, where + " is revolute without <limit>: give one, or make it continuous");
      link.limited = true;
      link.lower_rad = joint->limits->lower;
      link.upper_rad = joint->limits->upper;
      Require(std::isfinite(link.lower_rad) && std::isfinite(link.upper_rad) && link.lower_rad < link.upper_rad,
              where + " <limit lower = " + FormatNumber(link.lower_rad) + ", upper = " + FormatNumber(link.upper_rad) +
                  ">: lower must be < upper");
    }
    robot.links.push_back(link);
    Require(static_cast<int>(robot.links.size()) <= max_joints,
            file + ": the chain from '" + root_link + "' to '" + tip_link + "' has more than " +
                std::to_string(max_joints) + " moving joints; the simulator supports at most " + std::to_string(max_joints));
    body = InertialOf(child, file);
    pending = KDL::Frame::Identity();
  }
  Require(!robot.links.empty(), file + ": the chain from '" + root_link + "' to '" + tip_link +
                                    "' has only fixed joints: nothing moves");
  robot.links.back().mass_kg = body.m;
  robot.links.back().com_m = body.c;
  robot.links.back().inertia_com = body.Ic;
  robot.tip_in_last_link = pending;
  for (const UrdfLink& link : robot.links)
    Require(link.mass_kg > 0.0, file + ": link '" + link.link_name + "' (moved by joint '" + link.joint_name +
                                    "') has no mass (with the links fixed to it): every moving link needs an <inertial> with mass > 0");
  return robot;
}

KDL::Chain MakeKdlChain(const UrdfRobot& robot, const std::vector<double>& mass_scale,
                        const std::vector<double>& inertia_scale, double payload_kg,
                        const std::array<double, 3>& payload_offset_m) {
  KDL::Chain chain;
  const size_t n = robot.links.size();
  for (size_t i = 0; i < n; ++i) {
    const UrdfLink& link = robot.links[i];
    Body b;
    b.m = link.mass_kg * mass_scale[i];
    b.c = link.com_m;
    b.Ic = link.inertia_com * inertia_scale[i];
    if (i + 1 == n && payload_kg > 0.0) {
      Body payload;  // a point mass
      payload.m = payload_kg;
      payload.c = Apply(robot.tip_in_last_link,
                        Eigen::Vector3d(payload_offset_m[0], payload_offset_m[1], payload_offset_m[2]));
      b = Combined(b, payload);
    }
    const KDL::RotationalInertia Ic(b.Ic(0, 0), b.Ic(1, 1), b.Ic(2, 2), b.Ic(0, 1), b.Ic(0, 2), b.Ic(1, 2));
    // kdl_parser's convention: the joint origin and axis in the parent frame, the segment's tip
    // frame = the child link frame at q = 0, the inertia in that frame (about its centre of mass).
    const KDL::Joint joint(link.joint_name, link.origin.p, link.origin.M * link.axis, KDL::Joint::RotAxis);
    chain.addSegment(KDL::Segment(link.link_name, joint, link.origin,
                                  KDL::RigidBodyInertia(b.m, KDL::Vector(b.c.x(), b.c.y(), b.c.z()), Ic)));
  }
  return chain;
}

}  // namespace ofbtune
