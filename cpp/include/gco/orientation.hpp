#pragma once
/// The orientation constraint of the paper's "Orientations Constraint" section (Eq. 6-9,
/// Figs. 12-13) and Table 2's multiple critical orientations.

#include "gco/generalized_cylinder.hpp"
#include "gco/types.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace gco {

/// Markley et al. 2007 (Eq. 7-9): the unit eigenvector of the largest eigenvalue of
/// M = Σ w_i q_i q_iᵀ. Invariant to the sign of every q_i; rows are normalised first. Returned
/// with w >= 0. Throws std::invalid_argument on an empty set, a weight count that differs from
/// the rows, a zero, negative or non-finite weight, or a non-finite or zero quaternion.
Eigen::Quaterniond average_quaternion(const Quaternions& q,
                                      const Eigen::VectorXd& weights = Eigen::VectorXd());

/// Batched average_quaternion (one call for many sections): S sets of K quaternions, set s in row s of `q` (S × 4K, its
/// quaternion k in columns 4k..4k+3 as (x, y, z, w): a C-order (S, K, 4) array viewed as
/// S × 4K); `weights` S × K, or empty for all 1. Row s of the result (S × 4) is exactly
/// average_quaternion of set s. Throws as average_quaternion (naming the set), or on a q whose
/// column count is not a positive multiple of 4 or weights of another shape.
Quaternions average_quaternions(
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>& q,
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>& weights);

/// Fractions of the sections searched for the insertion point: excludes the shared starts and
/// ends where the demos coincide by construction (translated to one target, all end there).
struct InsertionWindow {
  double begin = 0.05;  ///< first fraction searched, in [0, 1)
  double end = 0.95;    ///< last fraction searched, in (begin, 1]
  void check() const;  ///< throws std::invalid_argument unless 0 <= begin < end <= 1
};

/// ŝ: the section of minimum area (Eq. 6) with index in [⌊begin·(n−1)⌋, ⌈end·(n−1)⌉]; the first
/// one on ties. Throws std::invalid_argument on a window outside [0, 1] or with begin >= end.
Eigen::Index insertion_point(const GeneralizedCylinder& gc, const InsertionWindow& window = {});

/// Which waypoints get a critical orientation (the paper's Table 2 and our extension).
enum class CriticalPolicy {
  Single,       ///< the paper's single critical orientation at the insertion point
  NearPlane,    ///< Table 2: every waypoint within component_half_diagonal of the plane
  EverySection  ///< one per section (our extension; cheap here)
};

/// How NearPlane with k > 0 chooses its k waypoints among the near-plane ones.
enum class Spread {
  Even,      ///< evenly by index (Table 2 as the paper describes it)
  Adaptive,  ///< greedily where the slerp between the keys departs most from the demos' mean
};

/// How critical_orientations chooses its waypoints and where the installation plane is.
struct CriticalOptions {
  /// Single, NearPlane or EverySection
  CriticalPolicy policy = CriticalPolicy::Single;
  /// NearPlane: 0 = all near-plane waypoints, else k spread among them (10, 100, 204); in
  /// [0, kMaxWaypoints] (a k above the near-plane count takes them all).
  Eigen::Index k = 0;
  /// NearPlane with k > 0: how the k are placed
  Spread spread = Spread::Even;
  /// Adaptive spread: the orientation profile's first and last keys (the start orientation and
  /// the final one, which orientation_profile is given); the planner fills them in.
  Eigen::Quaterniond profile_start = Eigen::Quaterniond::Identity();
  /// the final key (see profile_start)
  Eigen::Quaterniond profile_final = Eigen::Quaterniond::Identity();
  /// Adaptive spread: rows from here on are the goal anchoring's (their orientation is slerped
  /// to the seat whatever the keys say), so no key is spent there; -1: none. The planner fills it in.
  Eigen::Index anchored_from = -1;
  Eigen::Vector3d plane_point = Eigen::Vector3d::Zero();     ///< a point of the installation plane
  Eigen::Vector3d plane_normal = Eigen::Vector3d::UnitZ();  ///< its normal (any length > 0)
  double component_half_diagonal = 0.0;  ///< half the largest bounding-box diagonal, metres
  InsertionWindow window;                ///< for the insertion point
  /// Throws std::invalid_argument naming the field: k in [0, kMaxWaypoints], anchored_from
  /// >= -1, a finite plane point, a finite non-zero normal, a finite half diagonal >= 0, a
  /// valid window.
  void check() const;
};

/// The critical orientations of a cylinder: where they are and what they are.
struct CriticalOrientations {
  /// Waypoint indices, strictly increasing: indices into `trajectory` when one was given (its r
  /// rows cover the last r sections, as a Reproduction does), else section indices.
  std::vector<Eigen::Index> indices;
  Quaternions orientations;   ///< one row per index: Markley average of the aligned orientations
  Eigen::Index insertion = -1;  ///< ŝ as a waypoint index (-1 if before the trajectory's start)
};

/// Single: the average at the insertion point. NearPlane: every waypoint of `trajectory` (or Γ)
/// within component_half_diagonal of the plane gets the average of the aligned orientations at
/// its section (k > 0: k of them, spread evenly or by place_keys); the insertion point is always
/// included.
/// EverySection: every waypoint. Cost is one 4×4 eigenproblem per chosen index plus one O(n)
/// scan. Throws std::invalid_argument when the GC has no orientations, on invalid options
/// (CriticalOptions::check: a zero plane normal, k outside [0, kMaxWaypoints], a negative half
/// diagonal), or a trajectory longer than the GC.
CriticalOrientations critical_orientations(const GeneralizedCylinder& gc,
                                           const CriticalOptions& options,
                                           const Positions* trajectory = nullptr);

/// Adaptive key placement for a slerp profile over reference.rows() waypoints. The profile's
/// keys start as `start` at 0, `final` at the last waypoint and reference's rows at `forced`;
/// then, k times, the candidate where the slerp between its neighbouring keys departs most (by
/// angle) from its reference orientation becomes a key. Stops early when no candidate departs by more than 1e-7 rad.
/// Returns the chosen candidates plus `forced`, sorted and unique. Throws std::invalid_argument
/// on an index outside the waypoints, k outside [0, kMaxWaypoints] or a zero quaternion.
std::vector<Eigen::Index> place_keys(const Quaternions& reference,
                                     const std::vector<Eigen::Index>& candidates, Eigen::Index k,
                                     const Eigen::Quaterniond& start, const Eigen::Quaterniond& final,
                                     const std::vector<Eigen::Index>& forced = {});

/// n orientations: slerp (shortest arc) between the start orientation at 0, the critical
/// orientations at their indices in order, and the final orientation at n − 1. A critical index
/// at 0 or n − 1 takes precedence over start / final. Throws std::invalid_argument, before
/// anything is allocated, on n outside [1, kMaxWaypoints] (10^6), on indices out of [0, n−1]
/// or not increasing, or a row count that differs from the indices.
Quaternions orientation_profile(Eigen::Index n, const Eigen::Quaterniond& start,
                                const CriticalOrientations& critical,
                                const Eigen::Quaterniond& final);

}  // namespace gco
