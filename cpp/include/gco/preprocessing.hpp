#pragma once
/// Step 1 of the paper ("Generalized Cylinders for Robot Learning from Demonstration"): turn m
/// raw demonstrations of different lengths into m × n aligned poses. Our robust steps come
/// first and last: each demo is smoothed (strength chosen from its own data, see smooth()), and
/// demonstrations that disagree with the consensus are dropped and reported (see
/// PreprocessOptions::reject_outliers). Then, as the paper: idle runs are removed,
/// Ramer–Douglas–Peucker (RDP) picks key points on position AND orientation (a human tilts the
/// tile while the position barely moves; position-only RDP would delete exactly that), each demo
/// is resampled to n samples by arc length keeping the key points, and dynamic time warping (DTW)
/// on positions aligns every demo to a reference; orientations follow the same index map.

#include "gco/types.hpp"

#include <Eigen/Core>

#include <string>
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
/// arc length is parameterised by time. Throws std::invalid_argument, before anything is
/// allocated, when n is outside [2, kMaxResampleSamples] (10^6), n is smaller than the number of
/// key points, a key point is out of range, or angle_scale is negative.
Demonstration resample(const Demonstration& demo, Eigen::Index n,
                       const std::vector<Eigen::Index>& keypoints = {}, double angle_scale = 0.1);

/// Upper bound of a Sakoe–Chiba band (dtw, align, PreprocessOptions::band; < 0 means none):
/// the direction matrix is capped at 2^30 cells, so a wider band never constrains a pair that
/// fits, and the band arithmetic cannot overflow.
constexpr Eigen::Index kMaxDtwBand = Eigen::Index{1} << 30;

/// Result of DTW: total cost and the warping path from (0, 0) to (rows(a) − 1, rows(b) − 1).
struct DtwResult {
  double cost = 0.0;  ///< sum of the local costs along the path
  std::vector<std::pair<Eigen::Index, Eigen::Index>> path;  ///< (index in a, index in b), monotone
};

/// Exact DTW on positions. Local cost: the Euclidean distance |a_i − b_j|, summed along the path
/// (not the root of summed squares that dtaidistance and tslearn use). Steps (1,1), (1,0),
/// (0,1). `band` < 0: no constraint; otherwise a Sakoe–Chiba band |i − j| ≤ max(band, |n − m|)
/// (widened so that the end is reachable), band at most kMaxDtwBand (2^30). Ties prefer the diagonal, then (i − 1, j), then
/// (i, j − 1). One O(nm) pass over anti-diagonals (vectorised) with three rolling cost
/// diagonals and a band-compact uint8 direction matrix for the path. Throws
/// std::invalid_argument on an empty or non-finite input, a band above kMaxDtwBand, or when the
/// direction matrix would exceed 2^30 cells (use a band).
DtwResult dtw(const Positions& a, const Positions& b, Eigen::Index band = -1);

/// Exact DTW on poses, weighted as preprocessing weighs arc length: local cost
/// |p_a − p_b| + angle_scale · θ(q_a, q_b), θ the rotation angle between the orientations
/// (rotation_angle; quaternion rows normalised, sign-invariant) and angle_scale in metres per
/// radian (PreprocessOptions::angle_scale). Otherwise as dtw() on positions; angle_scale = 0
/// gives exactly that result. Throws std::invalid_argument also on a quaternion count that
/// differs from the positions, a zero or non-finite quaternion, or a negative or non-finite
/// angle_scale.
DtwResult dtw(const Positions& a, const Quaternions& qa, const Positions& b,
              const Quaternions& qb, double angle_scale, Eigen::Index band = -1);

/// What smooth() did to one demonstration.
struct Smoothed {
  Demonstration demo;             ///< the smoothed demonstration (same samples and times)
  double strength_position = 0;   ///< λ chosen by GCV for the positions (0: not smoothed)
  double strength_orientation = 0;  ///< λ chosen by GCV for the orientations
  double rms_position = 0;        ///< rms distance between raw and smoothed positions, metres
  double rms_angle = 0;           ///< rms angle between raw and smoothed orientations, radians
};

/// Whittaker–Henderson smoothing (a discrete smoothing spline) of positions and orientations:
/// x̂ = argmin |x − y|² + λ |D x|², D the second difference (no boundary condition, so a curve
/// that ends moving is not bent flat at its ends), one pentadiagonal system, O(n). The strength
/// λ is chosen from the data by generalized cross-validation, GCV(λ) = n·RSS / (n − tr H)²,
/// minimised over a log grid, separately for positions (x, y, z jointly) and orientations. Why
/// this rather than Savitzky–Golay: GCV needs no noise model (Savitzky–Golay needs a window and
/// a noise estimate), a clean curve gets λ ≈ 0 and is left as it was, and tr H has a closed form
/// up to the two boundary rows (Σ 1/(1 + λ μ_k²), μ_k = 2 − 2 cos(π k / n), exact for the
/// reflecting-end operator), so the search costs O(n) per λ. Orientations are smoothed on the
/// quaternion manifold by the chordal mean: the sign-continuous unit quaternions are smoothed as
/// vectors of R⁴ and projected back to unit norm, which is the rotation average that Markley's
/// method (Eq. 7–9) gives for nearby samples and needs no chart that could wrap. Samples are
/// taken as evenly spaced in time (a tracker's fixed rate); λ is capped so that the half-gain
/// period of the smoother stays under `max_period` seconds (from the median sample interval),
/// so no amount of noise can smooth away a deliberate motion. Demos shorter than 5 samples, or
/// `max_period` <= 0, are returned unchanged. Throws std::invalid_argument on an invalid demo
/// or a non-finite max_period.
Smoothed smooth(const Demonstration& demo, double max_period = 1.0);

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
  Eigen::Index band = -1;        ///< Sakoe–Chiba band half-width in samples (<= kMaxDtwBand); < 0: none
  AlignmentReference reference = AlignmentReference::Medoid;  ///< DTW reference
  // ---- robust steps (our extension; the paper assumes clean demonstrations)
  bool smooth = true;               ///< smooth() every demo before idle removal
  double smoothing_max_period = 1.0;  ///< seconds: cap of the smoother's half-gain period
  /// Drop demonstrations that disagree with the others (robust consensus, below) while more
  /// than `min_demonstrations` remain. Two scores per demo, each the median over the other
  /// demos: (a) the mean distance along their DTW path (metres, orientation counted at
  /// angle_scale m/rad) and (b) the distance between their final poses (every demonstration of
  /// one target ends on its seat). A demo is an outlier on a score when it exceeds median +
  /// max(outlier_threshold · 1.4826 · MAD, ratio · median, floor). The worst outlier is dropped
  /// first and the scores recomputed. Needs every pair's DTW (the medoid does too). The final
  /// pose carries most of the decision: demos start apart on purpose (a human picks the tile up
  /// wherever it lies), so a whole-path distance varies fourfold between clean demos, and the
  /// path score only catches gross route outliers.
  bool reject_outliers = true;
  double outlier_threshold = 3.5;   ///< robust z-score (scaled MADs) of an outlier
  double outlier_ratio = 1.0;       ///< ...and above (1 + ratio) × the median end score
  double outlier_path_ratio = 4.0;  ///< the same for the path score
  /// Path scores within this of the median are never outliers.
  double outlier_path_floor = 0.05;  ///< metres
  double outlier_end_floor = 0.01;   ///< metres, the same for final poses
  Eigen::Index min_demonstrations = 3;  ///< never keep fewer (the cylinder needs 3)
  /// Input indices never dropped as outliers: a corrective demonstration of the
  /// human-in-the-loop refinement differs from the others on purpose.
  std::vector<Eigen::Index> trusted;
  /// A warning (report) when the kept demos' final positions lie farther than this from their
  /// median: the tile has ±1.5 mm per axis between the webs, so seated ends lie within 4.2 mm
  /// of each other; farther apart they cannot all be seated (the planner's goal anchoring
  /// still ends on the seat).
  double end_tolerance = 5e-3;      ///< metres
  double end_angle_tolerance = 0.035;  ///< radians (2°), the same for final orientations
  /// Kept demos whose final positions lie farther than this from their median cannot be
  /// demonstrations of one target: std::invalid_argument naming the farthest (checked with 3
  /// or more kept; two are no consensus).
  double max_disagreement = 0.05;   ///< metres; <= 0: no check

  /// Upper bound of samples: DTW is O(n²) per pair of demonstrations.
  static constexpr Eigen::Index kMaxSamples = 10000;
  /// Throws std::invalid_argument naming the field and its range: samples in [2, kMaxSamples],
  /// every tolerance, floor, ratio and angle_scale finite and >= 0, smoothing_max_period and
  /// max_disagreement finite, min_demonstrations >= 1, band < 0 or at most kMaxDtwBand.
  void check() const;
};

/// Upper bound of resample()'s n (it is linear in n; this bounds its memory): kMaxWaypoints.
constexpr Eigen::Index kMaxResampleSamples = kMaxWaypoints;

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
  Eigen::Index reference = 0;  ///< index (into the input) of the reference demonstration
  // ---- robust steps; per-demo vectors are in input order
  std::vector<double> smoothing_position;     ///< λ of smooth() (0: not smoothed)
  std::vector<double> smoothing_orientation;  ///< λ of smooth()
  std::vector<double> noise_position;  ///< rms removed by smoothing, metres (a noise estimate)
  std::vector<double> noise_angle;     ///< the same for orientations, radians
  std::vector<double> path_score;      ///< consensus score (a), metres (0 when not computed)
  std::vector<double> end_score;       ///< consensus score (b), metres (0 when not computed)
  std::vector<Eigen::Index> kept;      ///< input indices of the aligned demonstrations, in order
  std::vector<Eigen::Index> dropped;   ///< input indices of the dropped ones, in drop order
  std::vector<std::string> drop_reasons;  ///< one sentence per dropped demo, naming it
  std::vector<std::string> warnings;      ///< e.g. demos that end farther apart than the opening
};

/// The aligned set and the report.
struct Preprocessed {
  AlignedSet aligned;       ///< m × n aligned poses
  PreprocessReport report;  ///< what was done
};

/// Validates every demo (Demonstration::validate), smooths it, removes idle runs, finds RDP key
/// points, resamples to n, drops outliers and aligns the kept ones to the reference by DTW:
/// m' × n poses; orientations follow the position index map (see align()). Throws
/// std::invalid_argument on an empty list or more than kMaxDemonstrations (200), an invalid demo
/// (a NaN sample, ...: the message names it), invalid options, or kept demos that disagree
/// beyond max_disagreement (names the farthest; fewer than min_demonstrations consistent ones
/// remain).
Preprocessed preprocess(const std::vector<Demonstration>& demos,
                        const PreprocessOptions& options = {});

/// Aligns already-resampled demos (each n samples) to the reference. For reference index j the
/// warping path matches a contiguous run [lo, hi] of the demo's samples; the aligned sample is the
/// demo taken at the fractional index (lo + hi) / 2 — position by linear interpolation,
/// orientation by slerp — so positions and orientations follow the same index map, every member
/// has exactly n samples and a half-index is not rounded away. The reference is returned
/// unchanged. `costs` (optional) receives each demo's DTW cost to the reference. Throws
/// std::invalid_argument on an empty list, more than kMaxDemonstrations (200), differing lengths
/// or a band above kMaxDtwBand.
AlignedSet align(const std::vector<Demonstration>& resampled, AlignmentReference reference,
                 Eigen::Index band, std::vector<double>* costs = nullptr,
                 Eigen::Index* reference_index = nullptr);

/// Angle in radians between the rotations of two unit quaternions (sign-invariant, accurate near 0).
double rotation_angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

}  // namespace gco
