#include "gco/transfer.hpp"

#include "gco/robot.hpp"

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>

namespace gco {
namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

constexpr double kTwoPi = 6.283185307179586;

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// OMPL's uniform sampler with a generator of its own, seeded: OMPL seeds each generator from a
/// process-wide sequence, so without this a plan would depend on what was planned before.
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

/// OMPL's simplifier with its shortcut picks drawn from a seeded generator.
class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

std::uint32_t seed32(std::uint64_t seed, int attempt) {
  // splitmix64: distinct, well-spread 32-bit seeds for (seed, attempt)
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(attempt + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return static_cast<std::uint32_t>((z ^ (z >> 31)) & 0xFFFFFFFFu) | 1u;
}

void check_range(const char* name, double v, double lo, double hi) {
  if (!(std::isfinite(v) && v > lo && v <= hi))
    throw std::invalid_argument(std::string("TransferOptions.") + name + " must be in (" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                                std::to_string(v));
}

/// `path` interpolated so no joint moves more than `spacing` between waypoints.
Eigen::MatrixXd densify(const og::PathGeometric& path, int dof, double spacing) {
  const auto n = path.getStateCount();
  std::vector<Eigen::VectorXd> rows;
  auto at = [&](std::size_t i) {
    const auto* s = path.getState(i)->as<ob::RealVectorStateSpace::StateType>();
    return Eigen::Map<const Eigen::VectorXd>(s->values, dof).eval();
  };
  Eigen::VectorXd prev = at(0);
  rows.push_back(prev);
  for (std::size_t i = 1; i < n; ++i) {
    const Eigen::VectorXd next = at(i);
    const double step = (next - prev).cwiseAbs().maxCoeff();
    const int pieces = std::max(1, static_cast<int>(std::ceil(step / spacing)));
    for (int k = 1; k <= pieces; ++k) rows.push_back(prev + (next - prev) * (double(k) / pieces));
    prev = next;
  }
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), dof);
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = rows[i];
  return out;
}

}  // namespace

void TransferOptions::check() const {
  check_range("max_planning_time", max_planning_time, 0.0, 600.0);
  check_range("check_resolution", check_resolution, 0.0, 1.0);
  check_range("waypoint_spacing", waypoint_spacing, 0.0, 1.0);
  if (!(std::isfinite(range) && range >= 0.0 && range <= 100.0))
    throw std::invalid_argument("TransferOptions.range must be in [0, 100] rad, got " +
                                std::to_string(range));
  if (attempts < 1 || attempts > 16)
    throw std::invalid_argument("TransferOptions.attempts must be in [1, 16], got " +
                                std::to_string(attempts));
}

const char* to_string(TransferStatus status) {
  switch (status) {
    case TransferStatus::Ok: return "Ok";
    case TransferStatus::StartInCollision: return "StartInCollision";
    case TransferStatus::GoalInCollision: return "GoalInCollision";
    case TransferStatus::NoPath: return "NoPath";
    case TransferStatus::SweepCollision: return "SweepCollision";
  }
  return "?";
}

TransferResult plan_transfer(const Scene& scene, const Robot& robot, const Eigen::VectorXd& from,
                             const Eigen::VectorXd& to, const TransferOptions& options) {
  options.check();
  if (!scene.has_robot()) throw std::runtime_error("plan_transfer: the scene has no robot");
  const int dof = robot.dof();
  Eigen::VectorXd lo = robot.lower_limits(), hi = robot.upper_limits();
  for (int j = 0; j < dof; ++j) {
    if (!std::isfinite(lo[j])) lo[j] = -kTwoPi;
    if (!std::isfinite(hi[j])) hi[j] = kTwoPi;
  }
  for (const auto* q : {&from, &to}) {
    const char* which = q == &from ? "from" : "to";
    if (q->size() != dof)
      throw std::invalid_argument(std::string("plan_transfer: '") + which + "' has " +
                                  std::to_string(q->size()) + " values, the robot " +
                                  std::to_string(dof) + " joints");
    if (!q->allFinite()) throw std::invalid_argument(std::string("plan_transfer: '") + which + "' is not finite");
    if ((q->array() < lo.array() - 1e-9).any() || (q->array() > hi.array() + 1e-9).any())
      throw std::invalid_argument(std::string("plan_transfer: '") + which + "' is outside the joint limits");
  }
  static std::once_flag quiet;
  std::call_once(quiet, [] { ompl::msg::setLogLevel(ompl::msg::LOG_NONE); });

  TransferResult out;
  if (auto c = scene.check_configuration(from)) {
    out.status = TransferStatus::StartInCollision;
    out.collision = *c;
    return out;
  }
  if (auto c = scene.check_configuration(to)) {
    out.status = TransferStatus::GoalInCollision;
    out.collision = *c;
    return out;
  }

  auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(dof));
  ob::RealVectorBounds bounds(static_cast<unsigned>(dof));
  for (int j = 0; j < dof; ++j) {
    bounds.setLow(static_cast<unsigned>(j), std::min(lo[j], std::min(from[j], to[j])));
    bounds.setHigh(static_cast<unsigned>(j), std::max(hi[j], std::max(from[j], to[j])));
  }
  space->setBounds(bounds);
  const double extent = space->getMaximumExtent();
  double resolution = options.check_resolution;

  for (int attempt = 0; attempt < options.attempts; ++attempt, resolution *= 0.5) {
    const std::uint32_t seed = seed32(options.seed, attempt);
    space->setStateSamplerAllocator(
        [seed](const ob::StateSpace* s) { return std::make_shared<SeededSampler>(s, seed); });
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([&scene, dof](const ob::State* state) {
      const auto* s = state->as<ob::RealVectorStateSpace::StateType>();
      return !scene.check_configuration(Eigen::Map<const Eigen::VectorXd>(s->values, dof)).has_value();
    });
    si->setStateValidityCheckingResolution(std::min(1.0, resolution / extent));
    si->setup();

    ob::ScopedState<ob::RealVectorStateSpace> start(space), goal(space);
    for (int j = 0; j < dof; ++j) {
      start[static_cast<unsigned>(j)] = from[j];
      goal[static_cast<unsigned>(j)] = to[j];
    }
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    pdef->setStartAndGoalStates(start, goal);
    auto planner = std::make_shared<og::RRTConnect>(si);
    if (options.range > 0) planner->setRange(options.range);
    planner->setProblemDefinition(pdef);
    planner->setup();

    auto t0 = std::chrono::steady_clock::now();
    const ob::PlannerStatus solved =
        planner->solve(ob::timedPlannerTerminationCondition(options.max_planning_time));
    out.planning_ms += ms_since(t0);
    ++out.attempts;
    if (solved != ob::PlannerStatus::EXACT_SOLUTION) {
      out.status = TransferStatus::NoPath;
      continue;  // the next seed may find one
    }
    auto& path = *pdef->getSolutionPath()->as<og::PathGeometric>();
    out.planned_states = static_cast<int>(path.getStateCount());
    t0 = std::chrono::steady_clock::now();
    SeededSimplifier(si, seed ^ 0x5bd1e995u).simplifyMax(path);
    out.simplify_ms += ms_since(t0);
    out.simplified_states = static_cast<int>(path.getStateCount());

    Eigen::MatrixXd q = densify(path, dof, options.waypoint_spacing);
    q.row(0) = from.transpose();  // the exact ends, not OMPL's copies
    q.row(q.rows() - 1) = to.transpose();
    t0 = std::chrono::steady_clock::now();
    out.sweep = scene.sweep_joints(q, /*continuous=*/true, /*measure_distance=*/true);
    out.validation_ms += ms_since(t0);
    if (out.sweep.collision_free) {
      out.status = TransferStatus::Ok;
      out.path = std::move(q);
      out.collision = Collision{};
      return out;
    }
    out.status = TransferStatus::SweepCollision;
    out.collision = out.sweep.first;
  }
  return out;
}

}  // namespace gco
