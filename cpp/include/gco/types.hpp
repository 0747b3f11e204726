#pragma once
/// Value types shared by every stage: poses, point sets and demonstrations.
/// Quaternions are stored as rows (x, y, z, w), Eigen's coefficient order.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <vector>

namespace gco {

using Positions = Eigen::Matrix<double, Eigen::Dynamic, 3>;    ///< n × 3, one point per row
using Quaternions = Eigen::Matrix<double, Eigen::Dynamic, 4>;  ///< n × 4, rows (x, y, z, w)

/// Upper bound of a waypoint or sample count that a function allocates for from a number it is
/// given, or of the waypoints it is given where its work grows with them: orientation_profile's
/// n, resample's n (kMaxResampleSamples), CriticalOptions::k and place_keys' k, the waypoints
/// of time_parameterize. 10^6 is far beyond any path (a plan has ~10^3 waypoints); beyond it a
/// std::invalid_argument names the argument before anything is allocated.
constexpr Eigen::Index kMaxWaypoints = 1000000;

/// Upper bound of the demonstrations in one set (preprocess, align, GeneralizedCylinder::encode
/// and so the planner): preprocessing aligns and keeps every pair by DTW (m² paths) and each
/// cylinder section solves an m × m spline system (m³), so m is bounded where memory and time
/// still are. Twice the CLI's 100 demonstrations per cell, which leaves room for corrections.
constexpr std::size_t kMaxDemonstrations = 200;

/// A 6-DOF pose: position in metres, unit quaternion.
struct Pose {
  /// metres
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  /// unit quaternion (x, y, z, w in Eigen's coefficients)
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();

  /// The pose as a rigid transform.
  Eigen::Isometry3d isometry() const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = orientation.toRotationMatrix();
    T.translation() = position;
    return T;
  }
};

/// Row i of an n × 4 quaternion matrix as an Eigen quaternion.
inline Eigen::Quaterniond quaternion_at(const Quaternions& q, Eigen::Index i) {
  return Eigen::Quaterniond(q(i, 3), q(i, 0), q(i, 1), q(i, 2));
}

/// Writes a quaternion into row i of an n × 4 quaternion matrix.
inline void set_quaternion(Quaternions& q, Eigen::Index i, const Eigen::Quaterniond& value) {
  q.row(i) << value.x(), value.y(), value.z(), value.w();
}

/// A demonstration: timed tool poses in the world frame, as recorded.
struct Demonstration {
  Eigen::VectorXd time;      ///< seconds, strictly increasing
  Positions positions;       ///< metres
  Quaternions orientations;  ///< unit quaternions (x, y, z, w)

  /// Number of samples.
  Eigen::Index size() const { return positions.rows(); }

  /// Throws std::invalid_argument naming the first problem: fewer than 2 samples, mismatched
  /// lengths, a non-finite value, a quaternion far from unit norm, or time that does not increase.
  void validate() const;
};

/// m demonstrations aligned to a common length n: row s of every member is the same phase.
struct AlignedSet {
  std::vector<Positions> positions;       ///< m matrices, each n × 3
  std::vector<Quaternions> orientations;  ///< m matrices, each n × 4, following the positions

  /// Number of demonstrations (m).
  std::size_t demonstrations() const { return positions.size(); }
  /// Samples per demonstration (n).
  Eigen::Index samples() const { return positions.empty() ? 0 : positions.front().rows(); }
};

}  // namespace gco
