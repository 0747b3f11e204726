#pragma once
/// Can a tile pass a grid opening? The geometry of the expert's strategy for square and
/// rectangular tiles: the tile is twisted by ψ, tilted by θ about a horizontal axis u in its
/// plane, and slid up its own plane, so its slice through the tees stays in one place.
///
/// Frames: the chord is the tile's side along u, the length its side across u (the way it
/// slides), t its thickness. The opening is the clear rectangle between the flanges,
/// (along the cell axis u is twisted from, along the other axis). A tee layer of height d (the
/// tee depth) cuts the tilted slab in a rectangle chord × w(θ), w(θ) = t / sin θ + d / tan θ,
/// turned by ψ. It passes when that rectangle fits the opening (conservative: the webs stand
/// wider apart than the flanges):
///   chord cos ψ + w sin ψ ≤ opening_u   and   chord sin ψ + w cos ψ ≤ opening_n.
/// A rigid slide at θ lifts the tile's far edge to d + length sin θ + t cos θ above the grid
/// plane when its near edge clears the tees: the plenum must be deeper than that.

#include <Eigen/Core>

namespace gco {

/// Width (m) of the tilted slab's slice through a horizontal layer of height `layer`:
/// thickness / sin θ + layer / tan θ. Throws std::invalid_argument unless 0 < θ ≤ π/2,
/// thickness > 0 and layer ≥ 0.
double slice_width(double thickness, double tilt, double layer);

/// True when the slice chord × width, twisted by ψ (rad, |ψ| ≤ π/2) from the opening's first
/// axis, fits the opening (opening_u, opening_n).
bool slice_fits(double chord, double width, double twist, const Eigen::Vector2d& opening);

/// The tile's passage through an opening at one twist.
struct Passage {
  double minimum_tilt = 0.0;  ///< rad: the smallest θ whose tee-layer slice fits
  double height = 0.0;        ///< m above the grid plane a rigid slide at that θ needs
};

/// The minimum tilt at twist ψ (bisection to 1e-9 rad: w(θ) falls as θ grows) and the height
/// above the grid plane of a rigid slide at it. `tile` is (chord, length, thickness), `opening`
/// (along the chord's axis, across it). Throws std::invalid_argument for non-positive or
/// non-finite sizes, |ψ| > π/2, and std::runtime_error when no tilt passes (the chord is too
/// long for the opening at this twist, even with the tile upright).
Passage opening_passage(const Eigen::Vector3d& tile, const Eigen::Vector2d& opening,
                        double tee_depth, double twist);

/// Height (m) above the grid plane of a tile (length, thickness) tilted by θ whose near edge
/// is at the top of a tee of depth `tee_depth`: tee_depth + length sin θ + thickness cos θ.
double passage_height(double length, double thickness, double tee_depth, double tilt);

/// The smallest roll φ (rad) about the tile's length at which its cross-section (chord,
/// thickness) spans at most `opening` across the length: chord cos φ + thickness sin φ ≤
/// opening, φ = atan2(t, c) + acos(opening / hypot(c, t)); 0 when the chord fits unrolled.
/// Rolled, a tile slid along its length crosses the opening with its long edges, so its span
/// across does not depend on the tilt. Throws std::invalid_argument for non-positive or
/// non-finite sizes, std::runtime_error when even on edge (thickness > opening) it does not fit.
double minimum_roll(double chord, double thickness, double opening);

/// Half the diagonal of a box of these edge lengths (m): the near-plane rule's
/// component_half_diagonal (a waypoint that far from the plane can have the box in it, whichever
/// way a square or rectangular tile is turned). Throws std::invalid_argument for a
/// non-positive or non-finite edge.
double component_half_diagonal(const Eigen::Vector3d& size);

}  // namespace gco
