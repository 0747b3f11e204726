#pragma once
/// Step 1 of the paper ("Generalized Cylinders for Robot Learning from Demonstration"): turn m
/// raw demonstrations of different lengths into m × n aligned poses. Idle runs are removed,
/// Ramer–Douglas–Peucker (RDP) picks key points on position AND orientation (a human tilts the
/// tile while the position barely moves; position-only RDP would delete exactly that), each demo
/// is resampled to n samples by arc length keeping the key points, and dynamic time warping (DTW)
/// on positions aligns every demo to a reference; orientations follow the same index map.

#include "gco/types.hpp"

#include <Eigen/Core>

#include <utility>
#include <vector>

namespace gco {

/// Indices (ascending) of the samples RDP keeps. A sample survives when it departs from the chord
/// between the kept neighbours by more than `eps_position` metres in position (distance to the
/// chord segment) OR `eps_angle` radians in orientation. The orientation chord is the slerp
/// between the chord's end orientations at the sample's interpolation parameter along the chord:
/// the projection of the sample's position onto the chord, clamped to [0, 1]; when the chord is
/// no longer than `eps_position` (an in-place motion, where that projection is noise) the time
/// fraction is used instead. Each split is made at the sample with the largest normalised
/// departure max(d/eps_position, angle/eps_angle) (ties: the earliest). First and last are always
/// kept. Throws std::invalid_argument on an invalid demo or a negative / non-finite tolerance.
std::vector<Eigen::Index> rdp_keypoints(const Demonstration& demo, double eps_position,
                                        double eps_angle);

/// Removes idle runs: a sample is dropped when neither its position (by more than
/// `idle_position` metres) nor its orientation (by more than `idle_angle` radians) differs from
/// the last kept sample. Comparing with the last kept sample (not the previous one) keeps slow
/// creeping motion. The first sample is always kept; the last is kept when it moved; the result
/// always has at least 2 samples (a fully idle demo keeps its first and last).
Demonstration remove_idle(const Demonstration& demo, double idle_position, double idle_angle);

/// Resamples to n samples uniformly by arc length, where orientation change counts as
/// `angle_scale` metres per radian (so a pure rotation is not collapsed to one point). The key
/// points (plus first and last, duplicates ignored) are kept as output samples; the n − 1
/// intervals are shared among the key-point segments greedily, each extra interval going to the
/// segment whose spacing is currently longest (this minimises the largest spacing). Positions and
/// time are interpolated linearly, orientations by slerp (made sign-continuous). A segment of zero
/// arc length is parameterised by time. Throws std::invalid_argument when n < 2, n is smaller than
/// the number of key points, a key point is out of range, or angle_scale is negative.
Demonstration resample(const Demonstration& demo, Eigen::Index n,
                       const std::vector<Eigen::Index>& keypoints = {}, double angle_scale = 0.1);

/// Result of DTW: total cost and the warping path from (0, 0) to (rows(a) − 1, rows(b) − 1).
struct DtwResult {
  double cost = 0.0;  ///< sum of Euclidean distances along the path
  std::vector<std::pair<Eigen::Index, Eigen::Index>> path;  ///< (index in a, index in b), monotone
};

/// Exact DTW on positions (Euclidean local cost, steps (1,1), (1,0), (0,1)). `band` < 0: no
/// constraint; otherwise a Sakoe–Chiba band |i − j| ≤ max(band, |n − m|) (widened so that the end
/// is reachable). Ties prefer the diagonal, then (i − 1, j), then (i, j − 1). One O(nm) pass with
/// two rolling cost rows and a band-compact uint8 direction matrix for the path. Throws
/// std::invalid_argument on an empty or non-finite input, or when the direction matrix would
/// exceed 2^30 cells (use a band).
DtwResult dtw(const Positions& a, const Positions& b, Eigen::Index band = -1);

/// Which demonstration the others are warped onto.
enum class AlignmentReference {
  Medoid,  ///< the demo with the least total DTW cost to all others (robust to an outlier demo)
  First,   ///< demonstration 0
};

/// Options of preprocess(); defaults follow the paper (n = 1,500).
struct PreprocessOptions {
  Eigen::Index samples = 1500;   ///< n, samples per aligned demonstration
  double eps_position = 1e-3;    ///< RDP position tolerance, metres
  double eps_angle = 0.01;       ///< RDP orientation tolerance, radians
  double idle_position = 1e-5;   ///< idle threshold, metres
  double idle_angle = 1e-5;      ///< idle threshold, radians
  double angle_scale = 0.1;      ///< metres of arc length per radian of rotation
  Eigen::Index band = -1;        ///< Sakoe–Chiba band half-width in samples; < 0: none
  AlignmentReference reference = AlignmentReference::Medoid;  ///< DTW reference
};

/// What preprocess() did, one entry per demonstration (input order).
struct PreprocessReport {
  std::vector<Eigen::Index> raw_samples;   ///< samples as recorded
  std::vector<Eigen::Index> idle_removed;  ///< samples removed as idle
  std::vector<Eigen::Index> keypoints;     ///< RDP key points kept (incl. first and last)
  std::vector<double> dtw_costs;           ///< DTW cost to the reference (0 for the reference)
  /// RDP tolerances actually used. When the data are noisier than the requested tolerances,
  /// nearly every sample would be pinned as a key point and uniform resampling defeated, so both
  /// are doubled (a zero one first set to 1e-6) until at most n / 2 key points remain.
  std::vector<double> eps_position_used;  ///< metres
  std::vector<double> eps_angle_used;     ///< radians
  Eigen::Index reference = 0;  ///< index of the reference demonstration
};

/// The aligned set and the report.
struct Preprocessed {
  AlignedSet aligned;       ///< m × n aligned poses
  PreprocessReport report;  ///< what was done
};

/// Validates every demo (Demonstration::validate), removes idle runs, finds RDP key points,
/// resamples to n and aligns all to the reference by DTW: m × n poses; orientations follow the
/// position index map (see align()). Throws std::invalid_argument on an empty list, an invalid
/// demo (message names it) or invalid options.
Preprocessed preprocess(const std::vector<Demonstration>& demos,
                        const PreprocessOptions& options = {});

/// Aligns already-resampled demos (each n samples) to the reference. For reference index j the
/// warping path matches a contiguous run [lo, hi] of the demo's samples; the aligned sample is the
/// demo taken at the fractional index (lo + hi) / 2 — position by linear interpolation,
/// orientation by slerp — so positions and orientations follow the same index map, every member
/// has exactly n samples and a half-index is not rounded away. The reference is returned
/// unchanged. `costs` (optional) receives each demo's DTW cost to the reference. Throws
/// std::invalid_argument on an empty list or differing lengths.
AlignedSet align(const std::vector<Demonstration>& resampled, AlignmentReference reference,
                 Eigen::Index band, std::vector<double>* costs = nullptr,
                 Eigen::Index* reference_index = nullptr);

/// Angle in radians between the rotations of two unit quaternions (sign-invariant, accurate near 0).
double rotation_angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

}  // namespace gco
