#pragma once
/// The generalized cylinder (GC) of the paper's "Generalized Cylinders for Robot Learning from
/// Demonstration" (Eq. 1-5): a centre axis Γ, a moving frame (tangent, ν, ξ) and one closed
/// cross-section curve per aligned sample, plus the reproduction of a new trajectory inside it.

#include "gco/types.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <vector>

namespace gco {

/// Options of GeneralizedCylinder::encode.
struct CylinderOptions {
  /// Floor of every boundary radius, metres. Degenerate sections (all points within this radius
  /// of Γ, or collinear with it, or not surrounding it) become a circle of exactly this radius.
  double minimum_radius = 1e-3;
  int boundary_samples = 64;  ///< default boundary resolution of mesh() and sampling bounds
  /// Tangents are central chords reaching at least this far from Γ(s) on each side, metres:
  /// above the axis noise of a hover (tile tilting in place), well below the path's bends.
  double tangent_span = 5e-3;

  static constexpr int kMaxBoundarySamples = 4096;  ///< upper bound of boundary_samples and mesh()
  /// Upper bound of the rows of one mesh() call, sections × boundary_samples (10^7 points,
  /// 240 MB): mesh(64) of a 10^5-section cylinder fits.
  static constexpr Eigen::Index kMaxMeshPoints = 10000000;
  /// Upper bound of minimum_radius and tangent_span (m), the bound of every coordinate: areas
  /// stay finite.
  static constexpr double kMaxLength = 1e6;
  /// Throws std::invalid_argument naming the field and its range: minimum_radius in
  /// (0, kMaxLength], boundary_samples in [3, kMaxBoundarySamples], tangent_span in
  /// [0, kMaxLength].
  void check() const;
};

/// A generalized cylinder encoded from m >= 3 aligned demonstrations of n samples.
///
/// Cross-section s: the m aligned points at s are projected onto the (ν, ξ) plane of frame s
/// relative to Γ(s). The curve through them is a closed, C², periodic cubic spline of the radius
/// over the angle, taken in the section's whitened coordinates (the points' 2-D covariance scaled
/// to isotropic; its smaller axis floored at minimum_radius). Why not a Cartesian chord-length
/// spline: with four points on a circle that curve encloses only 97% of πr² and may not be
/// star-shaped about Γ for odd inputs, so the ray Γ→g_s could cut it twice or miss it. The polar
/// spline in whitened coordinates passes through the same points, is exact for points on a
/// circle or an ellipse, and is star-shaped about Γ(s) by construction, so g_s along any ray is
/// unique and the inside test is exact. Angles are merged when two points share one (the larger
/// radius is kept, so the section still contains both). Fallback: where the C² spline strays
/// far outside its knot radii (two points at nearly one angle but different radii, common in
/// real aligned data), that section uses the shape-preserving C¹ periodic Hermite interpolant
/// (Fritsch–Carlson slopes) through the same points, which cannot overshoot. Radii are floored
/// at minimum_radius. Never NaN.
class GeneralizedCylinder {
 public:
  /// Eq. 2 and the cross sections. Throws std::invalid_argument when fewer than 3 or more than
  /// kMaxDemonstrations (200) demonstrations (each section solves an m × m spline system),
  /// fewer than 2 samples, sizes disagree, or a value is not finite. Orientations may be empty
  /// (then the orientation constraint is unavailable).
  static GeneralizedCylinder encode(const AlignedSet& aligned, const CylinderOptions& options = {});

  /// Number of cross-sections (the resampled length n).
  Eigen::Index sections() const { return axis_.rows(); }
  const Positions& axis() const { return axis_; }  ///< Γ, n × 3, mean of the aligned positions
  /// Columns: tangent, ν, ξ. These are rotation-minimizing frames (double reflection, Wang et
  /// al. 2008), not the paper's Frenet frame: the Frenet normal is undefined where Γ is straight
  /// (zero curvature) and flips by 180° at inflections, which would spin the cross sections and
  /// the carried offset of the reproduction. RMFs are continuous and twist-free.
  Eigen::Matrix3d frame(Eigen::Index s) const;
  /// |g_s Γ(s)|: distance from Γ(s) to the boundary along the ray at `angle` (radians from ν
  /// towards ξ) in the section plane. Always >= minimum_radius.
  double boundary_radius(Eigen::Index s, double angle) const;
  /// g_s: the boundary point along that ray, world coordinates.
  Eigen::Vector3d boundary_point(Eigen::Index s, double angle) const;
  /// Eq. 6, ½∮(x dy − y dx), evaluated exactly on the spline (Gauss–Legendre per knot interval).
  double area(Eigen::Index s) const;
  /// The area of every cross-section (m², Eq. 6).
  Eigen::VectorXd areas() const { return area_; }
  /// True when p lies inside the tube: on some section's slab and inside its curve.
  bool contains(const Eigen::Vector3d& p) const { return section_of(p).has_value(); }
  /// The section containing p: among the sections whose slab holds p (within half an axis step
  /// of the plane, or between the two neighbouring planes, which a bent axis needs), the one
  /// with p nearest its plane whose curve contains p's projection. O(n).
  std::optional<Eigen::Index> section_of(const Eigen::Vector3d& p) const;
  /// The section whose plane p lies on, without the inside test: from the nearest axis sample,
  /// a walk to where the signed plane offset changes sign.
  Eigen::Index nearest_section(const Eigen::Vector3d& p) const;
  /// A point uniformly distributed inside section s (rejection sampling; std::mt19937_64).
  Eigen::Vector3d sample(Eigen::Index s, std::uint64_t seed) const;
  /// Surface points for plotting: row s * boundary_samples + j is g_s at angle 2πj/boundary_samples.
  /// Throws std::invalid_argument, before anything is allocated, for boundary_samples outside
  /// [3, CylinderOptions::kMaxBoundarySamples] or more than CylinderOptions::kMaxMeshPoints rows.
  Positions mesh(int boundary_samples) const;
  /// The same rows for sections [first, last) only (row (s − first) * boundary_samples + j);
  /// the same bounds, and [first, last) within [0, sections()).
  Positions mesh(int boundary_samples, Eigen::Index first, Eigen::Index last) const;
  /// No boundary point of section s lies farther than this from Γ(s) (a bound from the
  /// spline's knot values and slopes, not a maximum).
  double radius_bound(Eigen::Index s) const;
  /// The aligned demonstrations it was encoded from.
  const AlignedSet& demonstrations() const { return aligned_; }
  /// The options it was encoded with.
  const CylinderOptions& options() const { return options_; }
  bool degenerate(Eigen::Index s) const;  ///< true when section s is the minimum-radius circle
  /// (x, y) of p in the (ν, ξ) plane of section s, relative to Γ(s).
  Eigen::Vector2d local(Eigen::Index s, const Eigen::Vector3d& p) const;

 private:
  GeneralizedCylinder() = default;
  void check_section(Eigen::Index s) const;
  double spline_radius(Eigen::Index s, double phi) const;  // whitened ρ(φ)
  // boundary_radius / boundary_point in the direction (cos, sin) = (dx, dy), unchecked.
  double radius_towards(Eigen::Index s, double dx, double dy) const;
  Eigen::Vector3d point_towards(Eigen::Index s, double dx, double dy) const;

  AlignedSet aligned_;
  CylinderOptions options_;
  Positions axis_;
  Eigen::Matrix<double, Eigen::Dynamic, 9> frames_;  // tangent, ν, ξ per row
  Eigen::Index stride_ = 0;                           // m: knot storage per section
  std::vector<int> knots_;                            // knot count per section, 0 = degenerate
  Eigen::VectorXd theta_, rho_, second_;              // n·m: knot angles, radii, ρ''
  Eigen::Matrix<double, Eigen::Dynamic, 4> whitening_;  // cos, sin of principal axis, σ1, σ2
  Eigen::VectorXd area_;
};

/// A reproduced trajectory (Eq. 3-5).
struct Reproduction {
  Positions positions;          ///< sections − start_section rows, from section start_section on
  double similarity_ratio = 0;  ///< η = |p0 Γ| / |g Γ| (> 1 when p0 is outside the section)
  /// the section of the first reproduced waypoint
  Eigen::Index start_section = 0;
};

/// Eq. 3-5: p0 is projected onto the plane of section `start` (row 0 of the result), η =
/// |p0Γ|/|gΓ|; the local (ν, ξ) offset is carried to the next frame (Eq. 3 with
/// rotation-minimizing frames) and rescaled so that |p Γ| = η |g Γ| there (Eq. 5). If
/// `first_waypoint` is given it is used on section start + 1 and η is taken from it (the
/// paper's vertex case, where section `start` collapses to p0). Throws std::invalid_argument on a
/// bad section index or non-finite input.
Reproduction reproduce(const GeneralizedCylinder& gc, const Eigen::Vector3d& p0,
                       Eigen::Index start = 0,
                       const std::optional<Eigen::Vector3d>& first_waypoint = std::nullopt);

}  // namespace gco
