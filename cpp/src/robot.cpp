// gco::Robot: urdfdom reads the URDF, we build the KDL chain ourselves (kdl_parser would pull
// ROS in) for the construction-time facts, and our own chain evaluates FK and Jacobians (each
// joint's fixed transform and axis precomputed once, Eigen on the hot path): KDL's Joint::pose
// caches its last result in mutable members, a data race on a chain shared between threads.
// Our own damped least squares solves IK. tests/cpp/test_robot_kdl.cpp checks the chain
// against KDL.
#include "gco/robot.hpp"

#include <console_bridge/console.h>
#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/segment.hpp>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace gco {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

KDL::Frame to_kdl(const urdf::Pose& p) {
  return KDL::Frame(
      KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
      KDL::Vector(p.position.x, p.position.y, p.position.z));
}

Pose to_pose(const KDL::Frame& f) {
  Pose p;
  p.position = Eigen::Vector3d(f.p.x(), f.p.y(), f.p.z());
  double x, y, z, w;
  f.M.GetQuaternion(x, y, z, w);
  p.orientation = Eigen::Quaterniond(w, x, y, z).normalized();
  return p;
}

void check_pose(const Pose& p, const std::string& what) {
  if (!p.position.allFinite() || !p.orientation.coeffs().allFinite()) {
    throw std::invalid_argument(what + " has a non-finite value");
  }
  const double n = p.orientation.norm();
  if (std::abs(n - 1.0) > 1e-6) {
    throw std::invalid_argument(what + " quaternion is not unit (norm " + std::to_string(n) + ")");
  }
}

// ------------------------------------------------------- urdfdom's messages
// urdfdom says why a URDF is malformed only through console_bridge, whose default handler
// prints to stderr (several lines per problem). While urdfdom parses, UrdfLog takes the place of
// console_bridge's handler and keeps the parsing thread's messages, which then go into the
// exception (or, after a successful build, are logged as before); other threads' messages pass on
// to the handler it replaced. The handler is process-wide, so one parse runs at a time.

struct LogLine {
  console_bridge::LogLevel level;
  std::string text;
  std::string file;
  int line;
};

class UrdfLogHandler final : public console_bridge::OutputHandler {
 public:
  // console_bridge calls this under its own lock, as it does useOutputHandler.
  void log(const std::string& text, console_bridge::LogLevel level, const char* filename,
           int line) override {
    if (std::this_thread::get_id() == owner.load()) {
      if (sink) sink->push_back({level, text, filename ? filename : "", line});
      return;
    }
    console_bridge::OutputHandler* next = forward.load();
    if (next && static_cast<int>(level) >= forward_level.load()) next->log(text, level, filename, line);
  }

  std::atomic<std::thread::id> owner{};  ///< the parsing thread; none between parses
  std::atomic<console_bridge::OutputHandler*> forward{nullptr};  ///< the handler replaced
  std::atomic<int> forward_level{0};     ///< the log level the other threads had
  std::vector<LogLine>* sink = nullptr;  ///< touched by the owner thread only
};

// Never destroyed: console_bridge keeps a "previous handler" pointer to it after a parse.
UrdfLogHandler& urdf_log_handler() {
  static UrdfLogHandler* handler = new UrdfLogHandler;
  return *handler;
}

/// Installs the handler for its lifetime; the previous handler and log level come back however
/// the parse ends.
class UrdfLog {
 public:
  explicit UrdfLog(std::vector<LogLine>& sink) : lock_(mutex()) {
    UrdfLogHandler& h = urdf_log_handler();
    previous_ = console_bridge::getOutputHandler();
    level_ = console_bridge::getLogLevel();
    h.sink = &sink;
    h.forward = previous_;
    h.forward_level = static_cast<int>(level_);
    h.owner = std::this_thread::get_id();
    // urdfdom reports a malformed document at ERROR: keep it even when logging is off.
    if (level_ > console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_ERROR);
    }
    console_bridge::useOutputHandler(&h);
  }
  ~UrdfLog() {
    console_bridge::useOutputHandler(previous_);
    console_bridge::setLogLevel(level_);
    UrdfLogHandler& h = urdf_log_handler();
    h.owner = std::thread::id();
    h.sink = nullptr;
  }
  UrdfLog(const UrdfLog&) = delete;
  UrdfLog& operator=(const UrdfLog&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  console_bridge::OutputHandler* previous_ = nullptr;
  console_bridge::LogLevel level_ = console_bridge::CONSOLE_BRIDGE_LOG_WARN;
};

/// The messages on one line: whitespace runs (urdfdom's texts hold newlines) become one space,
/// messages are joined by "; ".
std::string one_line(const std::vector<LogLine>& log) {
  std::string out;
  for (const LogLine& l : log) {
    std::string text;
    for (const char c : l.text) {
      const bool space = c == ' ' || c == '\t' || c == '\n' || c == '\r';
      if (space) {
        if (!text.empty() && text.back() != ' ') text += ' ';
      } else {
        text += c;
      }
    }
    while (!text.empty() && text.back() == ' ') text.pop_back();
    if (text.empty()) continue;
    out += (out.empty() ? "" : "; ") + text;
  }
  return out;
}

std::string status_list(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size() && i < 30; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > 30) s += ", ...";
  return s;
}

/// A rigid transform as a rotation matrix and a translation: the chain's arithmetic.
struct Rigid {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Rigid operator*(const Rigid& o) const { return {R * o.R, R * o.p + p}; }
  Rigid inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
};

Rigid to_rigid(const KDL::Frame& f) {
  Rigid r;
  for (int i = 0; i < 3; ++i) {
    r.p(i) = f.p(i);
    for (int j = 0; j < 3; ++j) r.R(i, j) = f.M(i, j);
  }
  return r;
}

Rigid to_rigid(const Pose& p) {
  return {p.orientation.normalized().toRotationMatrix(), p.position};
}

Pose to_pose(const Rigid& r) {
  Pose p;
  p.position = r.p;
  p.orientation = Eigen::Quaterniond(r.R).normalized();
  if (p.orientation.w() < 0) p.orientation.coeffs() *= -1.0;  // KDL's sign: w >= 0
  return p;
}

}  // namespace

const char* to_string(IkStatus status) {
  switch (status) {
    case IkStatus::Converged: return "Converged";
    case IkStatus::MaxIterations: return "MaxIterations";
    case IkStatus::JointLimits: return "JointLimits";
    case IkStatus::Unreachable: return "Unreachable";
    case IkStatus::Discontinuity: return "Discontinuity";
    case IkStatus::SolverError: return "SolverError";
  }
  return "Unknown";
}

struct Robot::Model {
  std::string name, base_link, tip_link;
  KDL::Chain chain;        ///< one segment per URDF joint (construction-time facts)
  /// One movable joint of the fast chain: the fixed transform from the previous joint's moving
  /// frame (or the base) to this joint's frame, then the motion about / along `axis` (unit, in
  /// the joint frame). Fixed URDF joints are folded into the next `fixed` (or into `tip`).
  struct Joint {
    Rigid fixed;
    bool fixed_rotates = true;     ///< false: fixed.R is exactly the identity (skip the product)
    Eigen::Vector3d axis;
    int axis_index = -1;           ///< 0/1/2 when axis is ±x/±y/±z exactly, else −1 (Rodrigues)
    double axis_sign = 1.0;
    bool prismatic = false;
  };
  std::vector<Joint> joints;
  Rigid tip;                       ///< last joint's moving frame → tip link
  std::vector<std::string> joint_names;
  Eigen::VectorXd lower, upper, velocity;
  Eigen::VectorXd sample_lower, sample_upper;  ///< finite ranges for random restarts
  std::vector<bool> revolute;                  ///< per joint: q and q ± 2π are the same pose
  double reach = kInf;
  Eigen::Vector3d first_joint_origin = Eigen::Vector3d::Zero();  ///< in the base frame
  // Collision links: the moving frame of movable joint `collision_joint` (−1 = the base)
  // times `collision_offset`.
  std::vector<std::string> collision_links;
  std::vector<int> collision_joint;
  std::vector<Rigid> collision_offset;
  std::vector<LinkShape> shapes;
};

namespace {

using ModelPtr = std::shared_ptr<Robot::Model>;

void add_shapes(const urdf::Link& link, std::vector<LinkShape>& out) {
  std::vector<urdf::CollisionSharedPtr> collisions = link.collision_array;
  if (collisions.empty() && link.collision) collisions.push_back(link.collision);
  for (const auto& c : collisions) {
    if (!c || !c->geometry) continue;
    LinkShape s;
    s.link = link.name;
    const KDL::Frame origin = to_kdl(c->origin);
    s.origin = to_pose(origin);
    switch (c->geometry->type) {
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(*c->geometry);
        s.kind = LinkShape::Kind::Box;
        s.size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& cy = static_cast<const urdf::Cylinder&>(*c->geometry);
        s.kind = LinkShape::Kind::Cylinder;
        s.size = Eigen::Vector3d(cy.radius, cy.length, 0.0);
        break;
      }
      case urdf::Geometry::SPHERE: {
        const auto& sp = static_cast<const urdf::Sphere&>(*c->geometry);
        s.kind = LinkShape::Kind::Sphere;
        s.size = Eigen::Vector3d(sp.radius, 0.0, 0.0);
        break;
      }
      default:
        continue;  // meshes: not supported by the box/cylinder scene (documented)
    }
    out.push_back(s);
  }
}

ModelPtr build_model(const urdf::ModelInterfaceSharedPtr& urdf_model, const std::string& base,
                     const std::string& tip) {
  auto model = std::make_shared<Robot::Model>();
  model->name = urdf_model->getName();
  model->base_link = base;
  model->tip_link = tip;

  std::vector<std::string> all_links;
  for (const auto& kv : urdf_model->links_) all_links.push_back(kv.first);
  auto base_link = urdf_model->getLink(base);
  if (!base_link) {
    throw std::invalid_argument("unknown base link '" + base + "' (links: " +
                                status_list(all_links) + ")");
  }
  auto tip_link = urdf_model->getLink(tip);
  if (!tip_link) {
    throw std::invalid_argument("unknown tip link '" + tip + "' (links: " +
                                status_list(all_links) + ")");
  }

  // Walk from the tip up to the base.
  std::vector<urdf::JointConstSharedPtr> joints;
  for (urdf::LinkConstSharedPtr l = tip_link; l->name != base;) {
    auto j = l->parent_joint;
    auto parent = l->getParent();
    if (!j || !parent) {
      throw std::invalid_argument("tip link '" + tip + "' does not descend from base link '" +
                                  base + "'");
    }
    joints.push_back(j);
    l = parent;
  }
  std::reverse(joints.begin(), joints.end());

  std::vector<double> lower, upper, velocity;
  std::vector<std::string> chain_links{base};
  // Fast chain: `acc` is the fixed transform from the last movable joint's moving frame (or the
  // base) to the current link; chain link k sits at link_joint[k] · link_offset[k].
  Rigid acc;
  int moving = -1;
  std::vector<int> link_joint{-1};
  std::vector<Rigid> link_offset{Rigid{}};
  for (const auto& j : joints) {
    const KDL::Frame parent_T_joint = to_kdl(j->parent_to_joint_origin_transform);
    if (j->type == urdf::Joint::FIXED) {
      acc = acc * to_rigid(parent_T_joint);
    } else if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS ||
               j->type == urdf::Joint::PRISMATIC) {
      Robot::Model::Joint fj;
      fj.fixed = acc * to_rigid(parent_T_joint);
      fj.fixed_rotates = !fj.fixed.R.isIdentity(0.0);
      const Eigen::Vector3d a(j->axis.x, j->axis.y, j->axis.z);
      fj.axis = a.norm() > 0 ? Eigen::Vector3d(a / a.norm()) : a;
      for (int k = 0; k < 3; ++k) {
        if (std::abs(fj.axis(k)) == 1.0) {
          fj.axis_index = k;
          fj.axis_sign = fj.axis(k);
        }
      }
      fj.prismatic = j->type == urdf::Joint::PRISMATIC;
      model->joints.push_back(fj);
      acc = Rigid{};
      ++moving;
    }
    link_joint.push_back(moving);
    link_offset.push_back(acc);
    const KDL::Vector axis = parent_T_joint.M * KDL::Vector(j->axis.x, j->axis.y, j->axis.z);
    KDL::Joint joint(j->name, KDL::Joint::None);
    switch (j->type) {
      case urdf::Joint::FIXED: break;
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
        joint = KDL::Joint(j->name, parent_T_joint.p, axis, KDL::Joint::RotAxis);
        break;
      case urdf::Joint::PRISMATIC:
        joint = KDL::Joint(j->name, parent_T_joint.p, axis, KDL::Joint::TransAxis);
        break;
      default:
        throw std::invalid_argument("joint '" + j->name +
                                    "' has a type gco cannot chain (floating or planar)");
    }
    if (j->type != urdf::Joint::FIXED) {
      if (axis.Norm() < 1e-9) throw std::invalid_argument("joint '" + j->name + "' has a zero axis");
      model->joint_names.push_back(j->name);
      double lo = -kInf, hi = kInf, vel = kInf;
      if (j->limits) {
        if (j->type != urdf::Joint::CONTINUOUS) {
          lo = j->limits->lower;
          hi = j->limits->upper;
        }
        if (j->limits->velocity > 0) vel = j->limits->velocity;
      }
      if (!(lo <= hi)) {
        throw std::invalid_argument("joint '" + j->name + "' has lower limit above upper limit");
      }
      lower.push_back(lo);
      upper.push_back(hi);
      model->revolute.push_back(j->type != urdf::Joint::PRISMATIC);
      velocity.push_back(vel);
    }
    model->chain.addSegment(KDL::Segment(j->child_link_name, joint, parent_T_joint));
    chain_links.push_back(j->child_link_name);
  }
  if (model->joint_names.empty()) {
    throw std::invalid_argument("the chain from '" + base + "' to '" + tip +
                                "' has no movable joints");
  }
  model->tip = acc;
  const auto n = static_cast<Eigen::Index>(lower.size());
  model->lower = Eigen::Map<Eigen::VectorXd>(lower.data(), n);
  model->upper = Eigen::Map<Eigen::VectorXd>(upper.data(), n);
  model->velocity = Eigen::Map<Eigen::VectorXd>(velocity.data(), n);
  model->sample_lower = model->lower.cwiseMax(-M_PI);
  model->sample_upper = model->upper.cwiseMin(M_PI);
  for (Eigen::Index i = 0; i < n; ++i) {
    // A one-sided infinite range: sample a 2π window next to the finite limit.
    if (std::isfinite(model->lower(i)) && !std::isfinite(model->upper(i)))
      model->sample_upper(i) = model->lower(i) + 2 * M_PI;
    if (!std::isfinite(model->lower(i)) && std::isfinite(model->upper(i)))
      model->sample_lower(i) = model->upper(i) - 2 * M_PI;
    if (std::isfinite(model->lower(i)) && std::isfinite(model->upper(i))) {
      model->sample_lower(i) = model->lower(i);
      model->sample_upper(i) = model->upper(i);
    }
  }

  // Reach bound: the tip is no farther from the first movable joint's origin than the sum of
  // the lengths of everything after it (revolute chains only).
  KDL::Frame base_T = KDL::Frame::Identity();
  bool after_first = false, prismatic = false;
  double reach = 0.0;
  for (unsigned s = 0; s < model->chain.getNrOfSegments(); ++s) {
    const KDL::Segment& seg = model->chain.getSegment(s);
    if (!after_first && seg.getJoint().getType() != KDL::Joint::None) {
      const KDL::Vector o = base_T * seg.getJoint().JointOrigin();
      model->first_joint_origin = Eigen::Vector3d(o.x(), o.y(), o.z());
      after_first = true;
      // The rest of this segment after the joint origin.
      reach += (seg.getFrameToTip().p - seg.getJoint().JointOrigin()).Norm();
    } else if (after_first) {
      reach += seg.getFrameToTip().p.Norm();
    }
    if (seg.getJoint().getType() == KDL::Joint::TransAxis) prismatic = true;
    base_T = base_T * seg.pose(0.0);
  }
  model->reach = prismatic ? kInf : reach;

  // Collision links: the chain's links, each followed by links fixed to it outside the chain.
  const std::set<std::string> in_chain(chain_links.begin(), chain_links.end());
  for (std::size_t k = 0; k < chain_links.size(); ++k) {
    struct Item { urdf::LinkConstSharedPtr link; KDL::Frame offset; };
    std::vector<Item> stack{{urdf_model->getLink(chain_links[k]), KDL::Frame::Identity()}};
    while (!stack.empty()) {
      const Item item = stack.back();
      stack.pop_back();
      const std::size_t before = model->shapes.size();
      add_shapes(*item.link, model->shapes);
      if (model->shapes.size() > before) {
        model->collision_links.push_back(item.link->name);
        model->collision_joint.push_back(link_joint[k]);
        model->collision_offset.push_back(link_offset[k] * to_rigid(item.offset));
      }
      // Push in reverse so children come out in URDF order.
      for (auto it = item.link->child_joints.rbegin(); it != item.link->child_joints.rend(); ++it) {
        const auto& cj = *it;
        if (cj->type != urdf::Joint::FIXED || in_chain.count(cj->child_link_name)) continue;
        auto child = urdf_model->getLink(cj->child_link_name);
        if (child) stack.push_back({child, item.offset * to_kdl(cj->parent_to_joint_origin_transform)});
      }
    }
  }
  return model;
}

/// R ← R · Rot(axis, angle), cheap for the coordinate axes every industrial URDF uses.
inline void rotate(Eigen::Matrix3d& R, const Robot::Model::Joint& j, double angle) {
  const double c = std::cos(angle), s = j.axis_sign * std::sin(angle);
  if (j.axis_index >= 0) {
    const int u = (j.axis_index + 1) % 3, v = (j.axis_index + 2) % 3;  // Rot(e_k): cols u, v mix
    const Eigen::Vector3d cu = R.col(u), cv = R.col(v);
    R.col(u) = c * cu + s * cv;
    R.col(v) = c * cv - s * cu;
    return;
  }
  R = R * Eigen::AngleAxisd(angle, j.axis).toRotationMatrix();
}

/// Base → tip at q, and with `J` (6 × dof) the geometric Jacobian in the base frame, reference
/// point the tip (KDL's ChainJntToJacSolver convention). `frames` (optional, dof entries)
/// receives each joint's moving frame. One pass, no allocation.
template <class Jacobian>
Rigid chain_at(const Robot::Model& m, const double* q, Jacobian* J, Rigid* frames = nullptr) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  const auto n = m.joints.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Robot::Model::Joint& j = m.joints[k];
    p += R * j.fixed.p;
    if (j.fixed_rotates) R = R * j.fixed.R;
    if (j.prismatic) {
      const Eigen::Vector3d z = R * j.axis;
      if (J) {
        J->col(static_cast<Eigen::Index>(k)) << z, Eigen::Vector3d::Zero();
      }
      p += q[k] * z;
    } else {
      if (J) {
        // Axis and origin now; the lever arm is completed once the tip is known.
        J->col(static_cast<Eigen::Index>(k)) << -p, R * j.axis;
      }
      rotate(R, j, q[k]);
    }
    if (frames) frames[k] = {R, p};
  }
  Rigid tip{R * m.tip.R, R * m.tip.p + p};
  if (J) {
    for (std::size_t k = 0; k < n; ++k) {
      if (m.joints[k].prismatic) continue;
      auto col = J->col(static_cast<Eigen::Index>(k));
      const Eigen::Vector3d z = col.template tail<3>();
      const Eigen::Vector3d lever = tip.p + col.template head<3>();  // tip − origin
      col.template head<3>() = z.cross(lever);
    }
  }
  return tip;
}

Rigid chain_at(const Robot::Model& m, const double* q) {
  return chain_at<Eigen::MatrixXd>(m, q, nullptr);
}

/// Per-call solver state (scratch only: everything is written before it is read, so no value
/// carries from one solve to the next).
struct Workspace {
  const Robot::Model& m;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J, J_new;
  Eigen::MatrixXd Jw, Jm;
  Eigen::VectorXi blocked;
  Eigen::VectorXd candidate, dq;
  explicit Workspace(const Robot::Model& model)
      : m(model), J(6, model.lower.size()), J_new(6, model.lower.size()),
        blocked(model.lower.size()), candidate(model.lower.size()), dq(model.lower.size()) {}
};

struct Attempt {
  Eigen::VectorXd q;
  double cost = kInf;  ///< weighted squared error
  double position_error = kInf, orientation_error = kInf;
  int iterations = 0;
  bool converged = false;
  bool solver_error = false;
};

/// The 6-vector error [Δp; Δθ] in the base frame, Δθ the rotation vector of R_t R(q)ᵀ. Computed
/// through a quaternion (KDL::diff rounds rotations below ~1e-6 rad to zero, which would make
/// the orientation tolerance meaningless).
Eigen::Matrix<double, 6, 1> pose_error(const Rigid& current, const Rigid& target,
                                       double& position_error, double& orientation_error) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = target.p - current.p;
  const Eigen::Matrix3d R = target.R * current.R.transpose();
  Eigen::Quaterniond q(R);
  if (q.w() < 0) q.coeffs() *= -1.0;
  const double x = q.x(), y = q.y(), z = q.z(), w = q.w();
  const double s = std::sqrt(x * x + y * y + z * z);
  // angle = 2 atan2(s, w); the rotation vector is angle · axis, with axis = v / s.
  const double scale = s > 1e-12 ? 2.0 * std::atan2(s, w) / s : 2.0 / std::max(w, 1e-300);
  e(3) = scale * x;
  e(4) = scale * y;
  e(5) = scale * z;
  position_error = e.head<3>().norm();
  orientation_error = e.tail<3>().norm();
  return e;
}

/// Levenberg–Marquardt in task space, q clamped into the limits after every step.
Attempt solve_from(Workspace& ws, const Rigid& target, const Eigen::VectorXd& start,
                   const IkOptions& opt) {
  const Robot::Model& m = ws.m;
  const double w = opt.orientation_weight;
  const bool position_only = w == 0.0;
  const int rows = position_only ? 3 : 6;
  const Eigen::Index n = m.lower.size();

  Attempt a;
  a.q = start.cwiseMax(m.lower).cwiseMin(m.upper);
  // Every evaluation also yields the Jacobian (one pass of the chain computes both): an accepted
  // candidate's Jacobian is then already at hand when the next step needs a fresh one.
  auto evaluate = [&](const Eigen::VectorXd& x, Eigen::Matrix<double, 6, Eigen::Dynamic>& J,
                      Eigen::Matrix<double, 6, 1>& e, double& pe, double& oe) -> double {
    const Rigid F = chain_at(m, x.data(), &J);
    e = pose_error(F, target, pe, oe);
    if (position_only) return pe * pe;
    return pe * pe + w * w * oe * oe;
  };
  auto converged = [&](double pe, double oe) {
    return pe <= opt.position_tolerance && (position_only || oe <= opt.orientation_tolerance);
  };

  auto& J = ws.J;            // at a.q
  auto& J_new = ws.J_new;    // at the candidate
  Eigen::MatrixXd& Jw = ws.Jw;
  Eigen::MatrixXd& Jm = ws.Jm;
  Eigen::VectorXi& blocked = ws.blocked;
  Eigen::VectorXd& candidate = ws.candidate;
  Eigen::VectorXd& dq = ws.dq;
  Jw.resize(rows, n);
  Jm.resize(rows, n);

  Eigen::Matrix<double, 6, 1> e;
  a.cost = evaluate(a.q, J, e, a.position_error, a.orientation_error);
  if (!std::isfinite(a.cost)) {
    a.solver_error = true;
    return a;
  }
  double lambda = 1e-4;
  const double max_step = 0.5;  // rad per iteration: keeps a singular Jacobian from throwing q far
  // Task-space matrices have at most 6 rows: fixed capacity, no heap traffic per iteration.
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
  SmallVec ew(rows);
  Small JJt(rows, rows), A(rows, rows);
  Eigen::LDLT<Small> ldlt(rows);
  Eigen::Matrix<double, 6, 1> e_new;
  int stalls = 0;
  // Chord steps: once the error falls fast (the quadratic regime near a solution), the last
  // Jacobian is reused for the next step; a chord step that fails just recomputes it.
  bool reuse = false;
  while (a.iterations < opt.max_iterations) {
    if (converged(a.position_error, a.orientation_error)) {
      a.converged = true;
      return a;
    }
    const bool fresh = !reuse;
    if (fresh) {
      Jw = J.topRows(rows);
      if (!position_only) Jw.bottomRows(3) *= w;
      JJt.noalias() = Jw * Jw.transpose();
    }
    ew = e.head(rows);
    if (!position_only) ew.tail(3) *= w;
    bool improved = false;
    reuse = false;
    while (a.iterations < opt.max_iterations) {
      ++a.iterations;
      A = JJt;
      A.diagonal().array() += lambda;
      ldlt.compute(A);
      dq.noalias() = Jw.transpose() * ldlt.solve(ew);
      // Active set: a joint sitting on a limit that the step pushes outward is frozen and the
      // step re-solved without it (clamping alone would throw that part of the step away).
      blocked.setZero(n);
      for (int pass = 0; pass < 3; ++pass) {
        bool any = false;
        for (Eigen::Index j = 0; j < n; ++j) {
          if (blocked(j)) continue;
          if ((a.q(j) <= m.lower(j) + 1e-12 && dq(j) < 0) || (a.q(j) >= m.upper(j) - 1e-12 && dq(j) > 0)) {
            blocked(j) = 1;
            any = true;
          }
        }
        if (!any) break;
        Jm = Jw;
        for (Eigen::Index j = 0; j < n; ++j)
          if (blocked(j)) Jm.col(j).setZero();
        A.noalias() = Jm * Jm.transpose();
        A.diagonal().array() += lambda;
        ldlt.compute(A);
        dq.noalias() = Jm.transpose() * ldlt.solve(ew);
      }
      const double big = dq.cwiseAbs().maxCoeff();
      if (big > max_step) dq *= max_step / big;
      candidate = (a.q + dq).cwiseMax(m.lower).cwiseMin(m.upper);
      double pe, oe;
      const double cost = evaluate(candidate, J_new, e_new, pe, oe);
      if (!std::isfinite(cost)) {
        a.solver_error = true;
        return a;
      }
      if (cost < a.cost) {
        stalls = (a.cost - cost) < 1e-14 * a.cost + 1e-30 ? stalls + 1 : 0;
        reuse = cost < 1e-2 * a.cost;
        a.q = candidate;
        a.cost = cost;
        a.position_error = pe;
        a.orientation_error = oe;
        e = e_new;
        J.swap(J_new);
        lambda = std::max(lambda * 0.1, 1e-12);
        improved = true;
        break;
      }
      if (!fresh) break;  // a stale Jacobian: recompute it before damping harder
      lambda *= 10.0;
      if (lambda > 1e8) break;
    }
    if (!improved && !fresh) continue;
    // A local minimum (often pinned at a limit): give the iterations to a restart instead.
    if (!improved || stalls > 5) break;
  }
  a.converged = converged(a.position_error, a.orientation_error);
  return a;
}

/// The restart generator, seeded on first use: seeding a mt19937_64 costs about as much as a
/// warm-started solve, and most solves never restart.
class LazyRng {
 public:
  explicit LazyRng(std::uint64_t seed) : seed_(seed) {}
  std::mt19937_64& get() {
    if (!rng_) rng_.emplace(seed_);
    return *rng_;
  }

 private:
  std::uint64_t seed_;
  std::optional<std::mt19937_64> rng_;
};

IkResult solve(Workspace& ws, const Rigid& target, const Eigen::VectorXd& seed,
               const IkOptions& opt, LazyRng& lazy_rng) {
  const Robot::Model& m = ws.m;
  IkResult result;
  const bool unreachable = (target.p - m.first_joint_origin).norm() > m.reach + opt.position_tolerance;

  Attempt best = solve_from(ws, target, seed, opt);
  int iterations = best.iterations;
  if (!best.converged && !best.solver_error && !unreachable) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Eigen::VectorXd start(m.lower.size());
    for (int r = 0; r < opt.restarts; ++r) {
      std::mt19937_64& rng = lazy_rng.get();
      for (Eigen::Index i = 0; i < start.size(); ++i) {
        start(i) = m.sample_lower(i) + u(rng) * (m.sample_upper(i) - m.sample_lower(i));
      }
      Attempt a = solve_from(ws, target, start, opt);
      iterations += a.iterations;
      if (a.solver_error) {
        best = a;
        break;
      }
      if (a.converged || a.cost < best.cost) best = a;
      if (a.converged) break;
    }
  }
  // Joints with more than a turn of range (KUKA a4/a6: ±350°): of the equivalent q ± 2πk,
  // return the one nearest the seed, so a restart never reads as a full-turn jump.
  for (Eigen::Index j = 0; j < best.q.size(); ++j) {
    if (!m.revolute[static_cast<std::size_t>(j)]) continue;
    const double s = std::min(std::max(seed(j), m.lower(j)), m.upper(j));
    while (best.q(j) - s > M_PI && best.q(j) - 2 * M_PI >= m.lower(j)) best.q(j) -= 2 * M_PI;
    while (s - best.q(j) > M_PI && best.q(j) + 2 * M_PI <= m.upper(j)) best.q(j) += 2 * M_PI;
  }
  result.q = best.q;
  result.position_error = best.position_error;
  result.orientation_error = best.orientation_error;
  result.iterations = iterations;
  if (best.solver_error) {
    result.status = IkStatus::SolverError;
  } else if (best.converged) {
    result.status = IkStatus::Converged;
  } else if (unreachable) {
    result.status = IkStatus::Unreachable;
  } else {
    const double eps = 1e-9;
    const bool pinned = ((best.q - m.lower).array() < eps).any() ||
                        ((m.upper - best.q).array() < eps).any();
    result.status = pinned ? IkStatus::JointLimits : IkStatus::MaxIterations;
  }
  return result;
}

void check_options(const IkOptions& o) { o.check(); }

}  // namespace

// ---------------------------------------------------------------- construction

Robot::Robot(std::shared_ptr<const Model> model) : model_(std::move(model)) {}

namespace {

/// A URDF parsed by urdfdom with its messages taken (UrdfLog): the model, and what urdfdom said.
struct Parsed {
  urdf::ModelInterfaceSharedPtr model;
  std::vector<LogLine> log;
};

Parsed parse_urdf(const std::string& xml) {
  if (xml.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw std::invalid_argument("malformed URDF: the document is empty");
  }
  Parsed out;
  std::string thrown;
  {
    const UrdfLog capture(out.log);
    try {
      out.model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      thrown = e.what();
    }
  }
  const std::string said = one_line(out.log);
  if (!thrown.empty()) {
    throw std::invalid_argument("malformed URDF: " + thrown + (said.empty() ? "" : "; " + said));
  }
  if (!out.model) {
    throw std::invalid_argument(
        "malformed URDF: " +
        (said.empty() ? std::string("urdfdom could not parse it (not XML, no <robot>, or an "
                                    "invalid link/joint)")
                      : "urdfdom: " + said));
  }
  return out;
}

std::string read_urdf_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("URDF file not found or unreadable: '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The links from `link` up to the root, `link` first.
std::vector<urdf::LinkConstSharedPtr> ancestry(const urdf::ModelInterface& m, const std::string& name) {
  urdf::LinkConstSharedPtr link = m.getLink(name);
  if (!link) throw std::invalid_argument("the URDF has no link '" + name + "'");
  std::vector<urdf::LinkConstSharedPtr> out;
  for (; link; link = link->getParent()) out.push_back(link);
  return out;
}

}  // namespace

Robot Robot::from_urdf_string(const std::string& xml, const std::string& base_link,
                              const std::string& tip_link) {
  Parsed parsed = parse_urdf(xml);
  const std::string said = one_line(parsed.log);
  std::shared_ptr<const Model> model;
  try {
    model = build_model(parsed.model, base_link, tip_link);
  } catch (const std::invalid_argument& e) {
    if (said.empty()) throw;
    throw std::invalid_argument(std::string(e.what()) + " (urdfdom: " + said + ")");
  }
  // A URDF that builds: urdfdom's warnings, if any, are logged as urdfdom would have.
  for (const LogLine& l : parsed.log) {
    console_bridge::log(l.file.c_str(), l.line, l.level, "%s", l.text.c_str());
  }
  return Robot(std::move(model));
}

Pose fixed_transform_from_urdf_string(const std::string& xml, const std::string& from,
                                      const std::string& to) {
  const Parsed parsed = parse_urdf(xml);
  const auto up_from = ancestry(*parsed.model, from), up_to = ancestry(*parsed.model, to);
  // the nearest common ancestor, then the fixed joints down each side to it
  std::size_t i = up_from.size(), j = up_to.size();
  while (i > 0 && j > 0 && up_from[i - 1] == up_to[j - 1]) --i, --j;
  auto branch = [&](const std::vector<urdf::LinkConstSharedPtr>& up, std::size_t n) {
    Rigid t;  // the common ancestor's frame to up[0]'s, through up[n-1] ... up[0]
    for (std::size_t k = n; k-- > 0;) {
      const urdf::JointConstSharedPtr& joint = up[k]->parent_joint;
      if (joint->type != urdf::Joint::FIXED) {
        throw std::invalid_argument("the chain from '" + from + "' to '" + to + "' is not rigid: "
                                    "it passes joint '" + joint->name + "' (" +
                                    (joint->type == urdf::Joint::PRISMATIC ? "prismatic" : "revolute")
                                    + ") between '" + joint->parent_link_name + "' and '" +
                                    joint->child_link_name + "'");
      }
      t = t * to_rigid(to_kdl(joint->parent_to_joint_origin_transform));
    }
    return t;
  };
  return to_pose(branch(up_from, i).inverse() * branch(up_to, j));
}

Pose fixed_transform_from_urdf_file(const std::string& path, const std::string& from,
                                    const std::string& to) {
  const std::string xml = read_urdf_file(path);
  try {
    return fixed_transform_from_urdf_string(xml, from, to);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(e.what()) + " [" + path + "]");
  }
}

Robot Robot::from_urdf_file(const std::string& path, const std::string& base_link,
                            const std::string& tip_link) {
  const std::string xml = read_urdf_file(path);
  try {
    return from_urdf_string(xml, base_link, tip_link);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(e.what()) + " [" + path + "]");
  }
}

// ---------------------------------------------------------------- facts

int Robot::dof() const { return static_cast<int>(model_->lower.size()); }
std::string Robot::name() const { return model_->name; }
std::string Robot::base_link() const { return model_->base_link; }
std::string Robot::tip_link() const { return model_->tip_link; }
std::vector<std::string> Robot::joint_names() const { return model_->joint_names; }
Eigen::VectorXd Robot::lower_limits() const { return model_->lower; }
Eigen::VectorXd Robot::upper_limits() const { return model_->upper; }
Eigen::VectorXd Robot::velocity_limits() const { return model_->velocity; }
double Robot::reach() const { return model_->reach; }

Eigen::VectorXd Robot::nominal_configuration() const {
  const Model& m = *model_;
  Eigen::VectorXd q(m.lower.size());
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    const bool lo = std::isfinite(m.lower(i)), hi = std::isfinite(m.upper(i));
    q(i) = lo && hi ? 0.5 * (m.lower(i) + m.upper(i)) : (lo ? m.lower(i) : (hi ? m.upper(i) : 0.0));
  }
  return q;
}

Pose Robot::base_pose() const { return base_; }

void Robot::set_base_pose(const Pose& world_T_base) {
  check_pose(world_T_base, "base pose");
  base_ = world_T_base;
  base_.orientation.normalize();
}

// ---------------------------------------------------------------- kinematics

namespace {
void check_q(const Eigen::VectorXd& q, int dof, const std::string& what) {
  if (q.size() != dof) {
    throw std::invalid_argument(what + " must have " + std::to_string(dof) + " joint values, got " +
                                std::to_string(q.size()));
  }
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    if (!std::isfinite(q(i)))
      throw std::invalid_argument(what + " has a non-finite value at joint " + std::to_string(i));
  }
}
}  // namespace

Pose Robot::forward_kinematics(const Eigen::VectorXd& q) const {
  check_q(q, dof(), "joint vector q");
  return to_pose(to_rigid(base_) * chain_at(*model_, q.data()));
}

std::vector<Pose> Robot::forward_kinematics(const Eigen::MatrixXd& q) const {
  if (q.cols() != dof()) {
    throw std::invalid_argument("joint matrix q must be N x " + std::to_string(dof()) + ", got " +
                                std::to_string(q.rows()) + " x " + std::to_string(q.cols()));
  }
  if (!q.allFinite()) throw std::invalid_argument("joint matrix q has a non-finite value");
  const Rigid base = to_rigid(base_);
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = q;
  std::vector<Pose> out(static_cast<std::size_t>(q.rows()));
  for (Eigen::Index i = 0; i < q.rows(); ++i) {
    out[static_cast<std::size_t>(i)] = to_pose(base * chain_at(*model_, rows.row(i).data()));
  }
  return out;
}

Eigen::MatrixXd Robot::jacobian(const Eigen::VectorXd& q) const {
  check_q(q, dof(), "joint vector q");
  Eigen::MatrixXd J(6, dof());
  chain_at(*model_, q.data(), &J);
  // chain_at's Jacobian is in the base frame (reference point the tip): rotate both halves.
  const Eigen::Matrix3d R = to_rigid(base_).R;
  J.topRows<3>() = R * J.topRows<3>();
  J.bottomRows<3>() = R * J.bottomRows<3>();
  return J;
}

double Robot::manipulability(const Eigen::VectorXd& q, double length) const {
  if (!(std::isfinite(length) && length > 0.0)) {
    throw std::invalid_argument("manipulability length must be finite and > 0, got " +
                                std::to_string(length));
  }
  Eigen::MatrixXd J = jacobian(q);
  J.topRows<3>() /= length;
  const double d = (J * J.transpose()).determinant();
  return std::sqrt(std::max(d, 0.0));  // rounding can give -1e-30 at a singularity
}

IkResult Robot::inverse_kinematics(const Pose& target, const Eigen::VectorXd& seed,
                                   const IkOptions& options) const {
  check_pose(target, "IK target");
  check_q(seed, dof(), "IK seed");
  check_options(options);
  Workspace ws(*model_);
  LazyRng rng(options.seed);
  const Rigid base_target = to_rigid(base_).inverse() * to_rigid(target);
  return solve(ws, base_target, seed, options, rng);
}

PathIkResult Robot::inverse_kinematics_path(const std::vector<Pose>& waypoints,
                                            const Eigen::VectorXd& seed,
                                            const IkOptions& options) const {
  if (waypoints.empty()) throw std::invalid_argument("IK path has no waypoints");
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    check_pose(waypoints[i], "IK waypoint " + std::to_string(i));
  }
  check_q(seed, dof(), "IK seed");
  check_options(options);
  Workspace ws(*model_);  // scratch reused along this path only
  LazyRng rng(options.seed);
  const Rigid base_inv = to_rigid(base_).inverse();
  const auto n = static_cast<Eigen::Index>(waypoints.size());
  PathIkResult out;
  out.q.resize(n, dof());
  out.status.resize(waypoints.size());
  out.position_error.resize(n);
  out.orientation_error.resize(n);
  Eigen::VectorXd previous = seed, before = seed, predicted(seed.size());
  IkOptions quick = options;  // the predicted seed gets one attempt, no restarts
  quick.restarts = 0;
  const Eigen::VectorXd& lo = model_->lower;
  const Eigen::VectorXd& hi = model_->upper;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Rigid target = base_inv * to_rigid(waypoints[k]);
    IkResult r;
    bool done = false;
    if (i >= 2 && out.status[k - 1] == IkStatus::Converged && out.status[k - 2] == IkStatus::Converged) {
      // Linear prediction from the last two solutions: on a smooth path the start error drops
      // from O(step) to O(step²), usually saving an iteration. If it fails, fall back below.
      predicted = (2.0 * previous - before).cwiseMax(lo).cwiseMin(hi);
      r = solve(ws, target, predicted, quick, rng);
      done = r.status == IkStatus::Converged;
    }
    if (!done) r = solve(ws, target, previous, options, rng);
    if (i > 0) {
      const double step = (r.q - previous).cwiseAbs().maxCoeff();
      out.max_joint_step = std::max(out.max_joint_step, step);
      if (r.status == IkStatus::Converged && step > options.max_joint_step) {
        r.status = IkStatus::Discontinuity;
      }
    }
    out.q.row(i) = r.q.transpose();
    out.status[k] = r.status;
    out.position_error(i) = r.position_error;
    out.orientation_error(i) = r.orientation_error;
    if (r.status != IkStatus::Converged && out.first_failure < 0) out.first_failure = i;
    before = previous;
    previous = r.q;
  }
  return out;
}

// ---------------------------------------------------------------- collision geometry

std::vector<LinkShape> Robot::collision_shapes() const { return model_->shapes; }
std::vector<std::string> Robot::collision_links() const { return model_->collision_links; }

std::vector<int> Robot::collision_link_joints() const {
  // collision_joint is the last movable joint at or before the link (−1: the base).
  std::vector<int> out;
  out.reserve(model_->collision_joint.size());
  for (const int j : model_->collision_joint) out.push_back(j + 1);
  return out;
}

std::vector<Pose> Robot::link_poses(const Eigen::VectorXd& q) const {
  Pose tool;
  return link_poses(q, tool);
}

std::vector<Pose> Robot::link_poses(const Eigen::VectorXd& q, Pose& tool_pose,
                                   Eigen::Matrix<double, 6, Eigen::Dynamic>* joint_axes) const {
  check_q(q, dof(), "joint vector q");
  const Model& m = *model_;
  std::vector<Rigid> frames(m.joints.size());
  const Rigid tip = chain_at<Eigen::MatrixXd>(m, q.data(), nullptr, frames.data());
  const Rigid base = to_rigid(base_);
  tool_pose = to_pose(base * tip);  // as forward_kinematics computes it
  if (joint_axes) {
    joint_axes->resize(6, static_cast<Eigen::Index>(m.joints.size()));
    for (std::size_t k = 0; k < m.joints.size(); ++k) {
      // The frame after the motion: its origin is on the axis, which the motion leaves fixed.
      joint_axes->col(static_cast<Eigen::Index>(k))
          << base.R * frames[k].p + base.p, base.R * (frames[k].R * m.joints[k].axis);
    }
  }
  std::vector<Pose> out;
  out.reserve(m.collision_links.size());
  for (std::size_t i = 0; i < m.collision_links.size(); ++i) {
    const int j = m.collision_joint[i];
    const Rigid& link = j < 0 ? Rigid{} : frames[static_cast<std::size_t>(j)];
    out.push_back(to_pose(base * (link * m.collision_offset[i])));
  }
  return out;
}

}  // namespace gco
