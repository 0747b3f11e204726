// gco::Robot: urdfdom reads the URDF, we build the KDL chain ourselves (kdl_parser would pull
// ROS in), KDL computes FK and Jacobians, and our own damped least squares solves IK.
#include "gco/robot.hpp"

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/segment.hpp>
#include <kdl/solveri.hpp>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

namespace gco {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

KDL::Frame to_kdl(const urdf::Pose& p) {
  return KDL::Frame(
      KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
      KDL::Vector(p.position.x, p.position.y, p.position.z));
}

KDL::Frame to_kdl(const Pose& p) {
  const Eigen::Quaterniond& q = p.orientation;
  return KDL::Frame(KDL::Rotation::Quaternion(q.x(), q.y(), q.z(), q.w()),
                    KDL::Vector(p.position.x(), p.position.y(), p.position.z()));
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

std::string status_list(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size() && i < 30; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > 30) s += ", ...";
  return s;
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
  KDL::Chain chain;        ///< one segment per URDF joint (link poses)
  KDL::Chain solver_chain; ///< the same kinematics, fixed segments folded into their parent (FK/IK)
  std::vector<std::string> joint_names;
  Eigen::VectorXd lower, upper, velocity;
  Eigen::VectorXd sample_lower, sample_upper;  ///< finite ranges for random restarts
  std::vector<bool> revolute;                  ///< per joint: q and q ± 2π are the same pose
  double reach = kInf;
  Eigen::Vector3d first_joint_origin = Eigen::Vector3d::Zero();  ///< in the base frame
  // Collision links: the frame of chain link `segment` (−1 = the base) times `offset`.
  std::vector<std::string> collision_links;
  std::vector<int> collision_segment;
  std::vector<KDL::Frame> collision_offset;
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
  for (const auto& j : joints) {
    const KDL::Frame parent_T_joint = to_kdl(j->parent_to_joint_origin_transform);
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
  // Fold each fixed segment into the one before it: Segment::pose(q) = joint(q) · f_tip, so a
  // fixed child only extends f_tip. Fewer frame products per FK/Jacobian, identical results.
  {
    std::vector<KDL::Segment> folded;
    for (unsigned s = 0; s < model->chain.getNrOfSegments(); ++s) {
      const KDL::Segment& seg = model->chain.getSegment(s);
      if (seg.getJoint().getType() == KDL::Joint::None && !folded.empty()) {
        const KDL::Segment& prev = folded.back();
        folded.back() = KDL::Segment(seg.getName(), prev.getJoint(),
                                     prev.getFrameToTip() * seg.getFrameToTip());
      } else {
        folded.push_back(seg);
      }
    }
    for (const auto& seg : folded) model->solver_chain.addSegment(seg);
  }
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
    const int segment = static_cast<int>(k) - 1;
    struct Item { urdf::LinkConstSharedPtr link; KDL::Frame offset; };
    std::vector<Item> stack{{urdf_model->getLink(chain_links[k]), KDL::Frame::Identity()}};
    while (!stack.empty()) {
      const Item item = stack.back();
      stack.pop_back();
      const std::size_t before = model->shapes.size();
      add_shapes(*item.link, model->shapes);
      if (model->shapes.size() > before) {
        model->collision_links.push_back(item.link->name);
        model->collision_segment.push_back(segment);
        model->collision_offset.push_back(item.offset);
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

/// Per-call solver state: KDL's solvers keep scratch memory, so they are not shared.
struct Workspace {
  const Robot::Model& m;
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainJntToJacSolver jac;
  KDL::JntArray q;
  KDL::Jacobian J;
  KDL::Frame F;
  explicit Workspace(const Robot::Model& model)
      : m(model), fk(model.solver_chain), jac(model.solver_chain),
        q(model.solver_chain.getNrOfJoints()), J(model.solver_chain.getNrOfJoints()) {}

  int fk_at(const Eigen::VectorXd& x) {
    q.data = x;
    return fk.JntToCart(q, F);
  }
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
/// through a quaternion: KDL::diff rounds rotations below ~1e-6 rad to zero, which would make
/// the orientation tolerance meaningless.
Eigen::Matrix<double, 6, 1> pose_error(const KDL::Frame& current, const KDL::Frame& target,
                                       double& position_error, double& orientation_error) {
  Eigen::Matrix<double, 6, 1> e;
  e(0) = target.p.x() - current.p.x();
  e(1) = target.p.y() - current.p.y();
  e(2) = target.p.z() - current.p.z();
  const KDL::Rotation R = target.M * current.M.Inverse();
  double x, y, z, w;
  R.GetQuaternion(x, y, z, w);
  if (w < 0) {
    x = -x;
    y = -y;
    z = -z;
    w = -w;
  }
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
Attempt solve_from(Workspace& ws, const KDL::Frame& target, const Eigen::VectorXd& start,
                   const IkOptions& opt) {
  const Robot::Model& m = ws.m;
  const double w = opt.orientation_weight;
  const bool position_only = w == 0.0;
  const int rows = position_only ? 3 : 6;
  const Eigen::Index n = m.lower.size();

  Attempt a;
  a.q = start.cwiseMax(m.lower).cwiseMin(m.upper);
  auto evaluate = [&](const Eigen::VectorXd& x, Eigen::Matrix<double, 6, 1>& e, double& pe,
                      double& oe) -> double {
    if (ws.fk_at(x) < 0) return -1.0;
    e = pose_error(ws.F, target, pe, oe);
    if (position_only) return pe * pe;
    return pe * pe + w * w * oe * oe;
  };
  auto converged = [&](double pe, double oe) {
    return pe <= opt.position_tolerance && (position_only || oe <= opt.orientation_tolerance);
  };

  Eigen::Matrix<double, 6, 1> e;
  a.cost = evaluate(a.q, e, a.position_error, a.orientation_error);
  if (a.cost < 0) {
    a.solver_error = true;
    return a;
  }
  double lambda = 1e-4;
  const double max_step = 0.5;  // rad per iteration: keeps a singular Jacobian from throwing q far
  // Task-space matrices have at most 6 rows: fixed capacity, no heap traffic per iteration.
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
  Eigen::MatrixXd Jw(rows, n), Jm(rows, n);
  Eigen::VectorXi blocked(n);
  SmallVec ew(rows);
  Small JJt(rows, rows), A(rows, rows);
  Eigen::LDLT<Small> ldlt(rows);
  Eigen::VectorXd candidate(n), dq(n);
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
      ws.q.data = a.q;
      if (ws.jac.JntToJac(ws.q, ws.J) < 0) {
        a.solver_error = true;
        return a;
      }
      Jw = ws.J.data.topRows(rows);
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
      blocked.setZero();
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
      const double cost = evaluate(candidate, e_new, pe, oe);
      if (cost < 0) {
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

IkResult solve(Workspace& ws, const KDL::Frame& target, const Eigen::VectorXd& seed,
               const IkOptions& opt, LazyRng& lazy_rng) {
  const Robot::Model& m = ws.m;
  IkResult result;
  const Eigen::Vector3d tp(target.p.x(), target.p.y(), target.p.z());
  const bool unreachable = (tp - m.first_joint_origin).norm() > m.reach + opt.position_tolerance;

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

namespace {
/// KDL's solvers allocate on construction, which is a measurable share of a warm-started
/// solve; each thread keeps the last one it built. Keyed by a weak_ptr, so a workspace is only
/// reused while the model whose chain it references is alive.
Workspace& workspace_for(const std::shared_ptr<const Robot::Model>& model) {
  struct Cache {
    std::weak_ptr<const Robot::Model> owner;
    std::unique_ptr<Workspace> ws;
  };
  thread_local Cache cache;
  if (!cache.ws || cache.owner.lock() != model) {
    cache.ws = std::make_unique<Workspace>(*model);
    cache.owner = model;
  }
  return *cache.ws;
}
}  // namespace

// ---------------------------------------------------------------- construction

Robot::Robot(std::shared_ptr<const Model> model) : model_(std::move(model)) {}

Robot Robot::from_urdf_string(const std::string& xml, const std::string& base_link,
                              const std::string& tip_link) {
  if (xml.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw std::invalid_argument("malformed URDF: the document is empty");
  }
  urdf::ModelInterfaceSharedPtr parsed;
  try {
    parsed = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("malformed URDF: ") + e.what());
  }
  if (!parsed) {
    throw std::invalid_argument(
        "malformed URDF: urdfdom could not parse it (not XML, no <robot>, or an invalid "
        "link/joint; urdfdom printed the detail on stderr)");
  }
  return Robot(build_model(parsed, base_link, tip_link));
}

Robot Robot::from_urdf_file(const std::string& path, const std::string& base_link,
                            const std::string& tip_link) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("URDF file not found or unreadable: '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  try {
    return from_urdf_string(ss.str(), base_link, tip_link);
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
  Workspace& ws = workspace_for(model_);
  if (ws.fk_at(q) < 0) throw std::runtime_error("KDL forward kinematics failed");
  return to_pose(to_kdl(base_) * ws.F);
}

std::vector<Pose> Robot::forward_kinematics(const Eigen::MatrixXd& q) const {
  if (q.cols() != dof()) {
    throw std::invalid_argument("joint matrix q must be N x " + std::to_string(dof()) + ", got " +
                                std::to_string(q.rows()) + " x " + std::to_string(q.cols()));
  }
  if (!q.allFinite()) throw std::invalid_argument("joint matrix q has a non-finite value");
  Workspace& ws = workspace_for(model_);
  const KDL::Frame base = to_kdl(base_);
  std::vector<Pose> out(static_cast<std::size_t>(q.rows()));
  for (Eigen::Index i = 0; i < q.rows(); ++i) {
    if (ws.fk_at(q.row(i).transpose()) < 0) throw std::runtime_error("KDL forward kinematics failed");
    out[static_cast<std::size_t>(i)] = to_pose(base * ws.F);
  }
  return out;
}

IkResult Robot::inverse_kinematics(const Pose& target, const Eigen::VectorXd& seed,
                                   const IkOptions& options) const {
  check_pose(target, "IK target");
  check_q(seed, dof(), "IK seed");
  check_options(options);
  Workspace& ws = workspace_for(model_);
  LazyRng rng(options.seed);
  const KDL::Frame base_target = to_kdl(base_).Inverse() * to_kdl(target);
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
  Workspace& ws = workspace_for(model_);
  LazyRng rng(options.seed);
  const KDL::Frame base_inv = to_kdl(base_).Inverse();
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
    const KDL::Frame target = base_inv * to_kdl(waypoints[k]);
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
  const Model& m = *model_;
  std::vector<int> out;
  out.reserve(m.collision_links.size());
  for (const int segment : m.collision_segment) {
    int joints = 0;
    for (int s = 0; s <= segment; ++s) {
      if (m.chain.getSegment(static_cast<unsigned>(s)).getJoint().getType() != KDL::Joint::None) {
        ++joints;
      }
    }
    out.push_back(joints);
  }
  return out;
}

std::vector<Pose> Robot::link_poses(const Eigen::VectorXd& q) const {
  check_q(q, dof(), "joint vector q");
  const Model& m = *model_;
  // One pass down the chain: frame of every segment tip.
  std::vector<KDL::Frame> frames;
  frames.reserve(m.chain.getNrOfSegments() + 1);
  KDL::Frame T = to_kdl(base_);
  frames.push_back(T);
  unsigned j = 0;
  for (unsigned s = 0; s < m.chain.getNrOfSegments(); ++s) {
    const KDL::Segment& seg = m.chain.getSegment(s);
    const bool moves = seg.getJoint().getType() != KDL::Joint::None;
    T = T * seg.pose(moves ? q(j) : 0.0);
    if (moves) ++j;
    frames.push_back(T);
  }
  std::vector<Pose> out;
  out.reserve(m.collision_links.size());
  for (std::size_t i = 0; i < m.collision_links.size(); ++i) {
    out.push_back(to_pose(frames[static_cast<std::size_t>(m.collision_segment[i] + 1)] *
                          m.collision_offset[i]));
  }
  return out;
}

}  // namespace gco
