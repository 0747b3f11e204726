// The ranges of every options struct, defined once: the C++ entry points call check(), and
// the Python bindings call the same functions instead of restating the bounds.
#include "gco/generalized_cylinder.hpp"
#include "gco/orientation.hpp"
#include "gco/planner.hpp"
#include "gco/preprocessing.hpp"
#include "gco/robot.hpp"

#include "bounds.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace gco {

namespace {

template <typename T>
[[noreturn]] void fail(const char* owner, const char* field, const char* range, T got) {
  std::ostringstream s;
  s << owner << "." << field << " must be " << range << ", got " << got;
  throw std::invalid_argument(s.str());
}

void positive(double v, const char* owner, const char* field) {
  if (!(std::isfinite(v) && v > 0)) fail(owner, field, "finite and > 0", v);
}

void non_negative(double v, const char* owner, const char* field) {
  if (!(std::isfinite(v) && v >= 0)) fail(owner, field, "finite and >= 0", v);
}

template <typename T>
void within(T v, T lo, T hi, const char* owner, const char* field) {
  if (!(v >= lo && v <= hi)) detail::out_of_range(std::string(owner) + "." + field, lo, hi, v);
}

}  // namespace

void IkOptions::check() const {
  positive(position_tolerance, "IkOptions", "position_tolerance");
  positive(orientation_tolerance, "IkOptions", "orientation_tolerance");
  non_negative(orientation_weight, "IkOptions", "orientation_weight");
  positive(max_joint_step, "IkOptions", "max_joint_step");
  within(max_iterations, 1, kMaxIterations, "IkOptions", "max_iterations");
  within(restarts, 0, kMaxRestarts, "IkOptions", "restarts");
}

void PreprocessOptions::check() const {
  within<Eigen::Index>(samples, 2, kMaxSamples, "PreprocessOptions", "samples");
  non_negative(eps_position, "PreprocessOptions", "eps_position");
  non_negative(eps_angle, "PreprocessOptions", "eps_angle");
  non_negative(idle_position, "PreprocessOptions", "idle_position");
  non_negative(idle_angle, "PreprocessOptions", "idle_angle");
  non_negative(angle_scale, "PreprocessOptions", "angle_scale");
  if (!std::isfinite(smoothing_max_period)) {
    fail("PreprocessOptions", "smoothing_max_period", "finite", smoothing_max_period);
  }
  for (const auto& [value, name] :
       {std::pair{outlier_threshold, "outlier_threshold"}, std::pair{outlier_ratio, "outlier_ratio"},
        std::pair{outlier_path_ratio, "outlier_path_ratio"},
        std::pair{outlier_path_floor, "outlier_path_floor"},
        std::pair{outlier_end_floor, "outlier_end_floor"}, std::pair{end_tolerance, "end_tolerance"},
        std::pair{end_angle_tolerance, "end_angle_tolerance"}}) {
    non_negative(value, "PreprocessOptions", name);
  }
  if (!std::isfinite(max_disagreement)) {
    fail("PreprocessOptions", "max_disagreement", "finite (<= 0: no check)", max_disagreement);
  }
  if (min_demonstrations < 1) fail("PreprocessOptions", "min_demonstrations", ">= 1", min_demonstrations);
  detail::check_optional_range<Eigen::Index>("PreprocessOptions.band", band, kMaxDtwBand);
}

void CylinderOptions::check() const {
  positive(minimum_radius, "CylinderOptions", "minimum_radius");
  non_negative(tangent_span, "CylinderOptions", "tangent_span");
  within(minimum_radius, 0.0, kMaxLength, "CylinderOptions", "minimum_radius");
  within(tangent_span, 0.0, kMaxLength, "CylinderOptions", "tangent_span");
  within(boundary_samples, 3, kMaxBoundarySamples, "CylinderOptions", "boundary_samples");
}

void InsertionWindow::check() const {
  if (!(0 <= begin && begin < end && end <= 1)) {
    std::ostringstream s;
    s << "insertion window must satisfy 0 <= begin < end <= 1, got (" << begin << ", " << end
      << ")";
    throw std::invalid_argument(s.str());
  }
}

void CriticalOptions::check() const {
  within<Eigen::Index>(k, 0, kMaxWaypoints, "CriticalOptions", "k");
  if (anchored_from < -1) fail("CriticalOptions", "anchored_from", "a row or -1 (none)", anchored_from);
  if (!plane_point.allFinite()) {
    throw std::invalid_argument("CriticalOptions.plane_point must be finite");
  }
  if (!plane_normal.allFinite() || !(plane_normal.norm() > 0) ||
      !std::isfinite(plane_normal.norm())) {
    throw std::invalid_argument("CriticalOptions.plane_normal must be finite and non-zero");
  }
  non_negative(component_half_diagonal, "CriticalOptions", "component_half_diagonal");
  window.check();
}

void PlannerOptions::check() const {
  critical.check();
  cylinder.check();
  ik.check();
  non_negative(coplanar_tolerance, "PlannerOptions", "coplanar_tolerance");
  non_negative(connection_spacing, "PlannerOptions", "connection_spacing");
  if (guide < -1) fail("PlannerOptions", "guide", "a demonstration index or -1 (none)", guide);
  if (!(shift_ratio >= 0 && shift_ratio <= 1)) {
    fail("PlannerOptions", "shift_ratio", "in [0, 1]", shift_ratio);
  }
  positive(anchor_length, "PlannerOptions", "anchor_length");
  non_negative(anchor_hold, "PlannerOptions", "anchor_hold");
  within(seat_symmetry, 1, kMaxSeatSymmetry, "PlannerOptions", "seat_symmetry");
  if (!(start_clearance >= 0 && start_clearance <= 0.1)) {
    fail("PlannerOptions", "start_clearance", "in [0, 0.1] m", start_clearance);
  }
}

}  // namespace gco
