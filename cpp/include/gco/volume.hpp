#pragma once
/// The paper's placement metric: how much of the desired tile volume the placed tile misses.

#include "gco/shapes.hpp"

namespace gco {

/// Exact volume of the intersection of two oriented boxes (m³).
///
/// Box `a` is clipped, as a closed convex polyhedron, by the six half-spaces of `b` (each cut
/// closes the polyhedron with a cap polygon on the cutting plane); the volume of the result
/// follows from the divergence theorem, V = 1/3 Σ_f area_f · (n_f · (p_f − c)). Touching boxes
/// (shared face, edge or corner) give 0. Throws std::invalid_argument for a non-positive or
/// non-finite size, a non-finite pose or a quaternion far from unit norm (|‖q‖ − 1| > 1e-5).
double intersection_volume(const OrientedBox& a, const OrientedBox& b);

/// The paper's metric: volume(desired) − volume(desired ∩ placed), in m³ (0 for a perfect
/// placement, desired.volume() when the boxes do not overlap).
double volumetric_difference(const OrientedBox& desired, const OrientedBox& placed);

/// The success threshold for a tile of the given edge lengths, in m³: largest side × smallest
/// side × 0.005 m, the paper's 60 cm × 1 cm × 0.5 cm = 30 cm³ rule (a lateral shift of 5 mm).
/// Throws std::invalid_argument for a non-positive or non-finite size, or one beyond kMaxBoxExtent.
double volumetric_threshold(const Eigen::Vector3d& tile_size);

/// Largest accepted box edge and centre coordinate (m): far beyond any worksite, and small
/// enough that volumes, intersection clipping and thresholds cannot overflow.
constexpr double kMaxBoxExtent = 1e6;

/// Throws std::invalid_argument naming `what` when `box` has a non-positive or non-finite size,
/// a non-finite position, an edge or a coordinate beyond kMaxBoxExtent, or a quaternion far
/// from unit norm.
void validate_box(const OrientedBox& box, const char* what);

}  // namespace gco
