#include "gco/orientation.hpp"

#include "bounds.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace gco {

namespace {

// Accumulates w q qᵀ for one quaternion row; rows are normalised first (Markley assumes unit).
void accumulate(Eigen::Matrix4d& M, const Eigen::Vector4d& q, double w, Eigen::Index row) {
  const double norm = q.norm();
  if (!std::isfinite(norm) || norm < 1e-12) {
    throw std::invalid_argument("quaternion " + std::to_string(row) + " is zero or not finite");
  }
  const Eigen::Vector4d u = q / norm;
  M.noalias() += w * u * u.transpose();
}

double det3(const Eigen::Matrix4d& A, int skip_row, int skip_col) {
  int r[3], c[3];
  for (int i = 0, a = 0, b = 0; i < 4; ++i) {
    if (i != skip_row) r[a++] = i;
    if (i != skip_col) c[b++] = i;
  }
  return A(r[0], c[0]) * (A(r[1], c[1]) * A(r[2], c[2]) - A(r[1], c[2]) * A(r[2], c[1])) -
         A(r[0], c[1]) * (A(r[1], c[0]) * A(r[2], c[2]) - A(r[1], c[2]) * A(r[2], c[0])) +
         A(r[0], c[2]) * (A(r[1], c[0]) * A(r[2], c[1]) - A(r[1], c[1]) * A(r[2], c[0]));
}

/// The unit eigenvector of the largest eigenvalue of the symmetric PSD M (Davenport's q-method
/// solved as QUEST does): λ by Newton on the characteristic polynomial from trace(M) >= λmax
/// (monotone from above: every root is real), refined to its floating-point limit, then the
/// eigenvector as the largest column of adj(M − λI) = Π(λ_i − λ) v vᵀ. When the top eigenvalue
/// is (nearly) repeated that column vanishes and the full symmetric eigensolver decides.
Eigen::Vector4d top_eigenvector(const Eigen::Matrix4d& M) {
  const Eigen::Matrix4d M2 = M * M;
  const double t1 = M.trace(), t2 = M2.trace(), t3 = (M2 * M).trace();
  // det(λI − M) = λ⁴ + c3 λ³ + c2 λ² + c1 λ + c0 (Faddeev–LeVerrier / Newton's identities).
  const double c3 = -t1;
  const double c2 = 0.5 * (t1 * t1 - t2);
  const double c1 = -(t1 * t1 * t1 - 3.0 * t1 * t2 + 2.0 * t3) / 6.0;
  const double c0 = M.determinant();
  double lambda = t1;
  for (int it = 0; it < 100; ++it) {
    const double p = (((lambda + c3) * lambda + c2) * lambda + c1) * lambda + c0;
    const double dp = ((4.0 * lambda + 3.0 * c3) * lambda + 2.0 * c2) * lambda + c1;
    if (!(dp > 0.0)) break;
    const double next = lambda - p / dp;
    if (!(next < lambda)) break;  // no more progress from above: converged
    lambda = next;
  }
  const Eigen::Matrix4d A = M - lambda * Eigen::Matrix4d::Identity();
  int best = 0;
  double diag[4];
  for (int j = 0; j < 4; ++j) {
    diag[j] = std::abs(det3(A, j, j));  // ∝ v_j²
    if (diag[j] > diag[best]) best = j;
  }
  const double top = diag[best];
  const double scale = std::max(t1, 1e-300);
  if (top > 1e-9 * scale * scale * scale) {
    Eigen::Vector4d v;
    for (int i = 0; i < 4; ++i) v(i) = ((i + best) % 2 ? -1.0 : 1.0) * det3(A, best, i);
    const double norm = v.norm();
    if (std::isfinite(norm) && norm > 0.0) return v / norm;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(M);
  return es.eigenvectors().col(3);  // eigenvalues ascending
}

Eigen::Quaterniond largest_eigenvector(const Eigen::Matrix4d& M) {
  Eigen::Vector4d v = top_eigenvector(M);
  if (v(3) < 0.0) v = -v;
  v.normalize();
  return Eigen::Quaterniond(v(3), v(0), v(1), v(2));
}

// Average of the aligned orientations at section s, without allocation.
Eigen::Quaterniond section_average(const AlignedSet& aligned, Eigen::Index s) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  for (std::size_t i = 0; i < aligned.orientations.size(); ++i) {
    accumulate(M, aligned.orientations[i].row(s).transpose(), 1.0, static_cast<Eigen::Index>(i));
  }
  return largest_eigenvector(M);
}

Eigen::Quaterniond unit_arg(const Eigen::Quaterniond& q, const char* name) {
  const double norm = q.coeffs().norm();
  if (!std::isfinite(norm) || norm < 1e-12) {
    throw std::invalid_argument(std::string(name) + " quaternion is zero or not finite");
  }
  return Eigen::Quaterniond(q.coeffs() / norm);
}

}  // namespace

Eigen::Quaterniond average_quaternion(const Quaternions& q, const Eigen::VectorXd& weights) {
  if (q.rows() == 0) throw std::invalid_argument("average_quaternion: empty quaternion set");
  const bool weighted = weights.size() > 0;
  if (weighted && weights.size() != q.rows()) {
    throw std::invalid_argument("average_quaternion: " + std::to_string(weights.size()) +
                                " weights for " + std::to_string(q.rows()) + " quaternions");
  }
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  // The average does not depend on the weights' scale: dividing by the largest keeps M finite.
  const double scale = weighted ? weights.cwiseAbs().maxCoeff() : 1.0;
  for (Eigen::Index i = 0; i < q.rows(); ++i) {
    const double w = weighted ? weights(i) : 1.0;
    if (!std::isfinite(w) || !(w > 0.0)) {
      throw std::invalid_argument("average_quaternion: weight " + std::to_string(i) +
                                  " must be positive and finite, got " + std::to_string(w));
    }
    accumulate(M, q.row(i).transpose(), w / scale, i);
  }
  return largest_eigenvector(M);
}

Quaternions average_quaternions(
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>& q,
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>& weights) {
  const Eigen::Index sets = q.rows(), k = q.cols() / 4;
  if (q.cols() % 4 != 0 || k == 0) {
    throw std::invalid_argument("average_quaternions: each set needs K >= 1 quaternions of 4 values, got " +
                                std::to_string(q.cols()) + " columns");
  }
  const bool weighted = weights.size() > 0;
  if (weighted && (weights.rows() != sets || weights.cols() != k)) {
    throw std::invalid_argument("average_quaternions: weights are " + std::to_string(weights.rows()) +
                                " x " + std::to_string(weights.cols()) + " for " +
                                std::to_string(sets) + " sets of " + std::to_string(k));
  }
  Quaternions out(sets, 4);
  for (Eigen::Index s = 0; s < sets; ++s) {
    // The same accumulation and eigen-solver as one call: the batch equals the loop bit for bit.
    Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
    const double scale = weighted ? weights.row(s).cwiseAbs().maxCoeff() : 1.0;
    for (Eigen::Index i = 0; i < k; ++i) {
      const double w = weighted ? weights(s, i) : 1.0;
      if (!std::isfinite(w) || !(w > 0.0)) {
        throw std::invalid_argument("average_quaternion: set " + std::to_string(s) + ", weight " +
                                    std::to_string(i) + " must be positive and finite, got " +
                                    std::to_string(w));
      }
      try {
        accumulate(M, q.row(s).segment<4>(4 * i).transpose(), w / scale, i);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("average_quaternion: set " + std::to_string(s) + ": " + e.what());
      }
    }
    set_quaternion(out, s, largest_eigenvector(M));
  }
  return out;
}

Eigen::Index insertion_point(const GeneralizedCylinder& gc, const InsertionWindow& window) {
  window.check();
  const Eigen::Index n = gc.sections();
  const double last = static_cast<double>(n - 1);
  Eigen::Index lo = static_cast<Eigen::Index>(std::floor(window.begin * last));
  Eigen::Index hi = static_cast<Eigen::Index>(std::ceil(window.end * last));
  lo = std::clamp<Eigen::Index>(lo, 0, n - 1);
  hi = std::clamp<Eigen::Index>(hi, lo, n - 1);
  const Eigen::VectorXd& a = gc.areas();
  Eigen::Index best = lo;
  for (Eigen::Index s = lo + 1; s <= hi; ++s) {
    if (a(s) < a(best)) best = s;
  }
  return best;
}

CriticalOrientations critical_orientations(const GeneralizedCylinder& gc,
                                           const CriticalOptions& options,
                                           const Positions* trajectory) {
  options.check();
  const AlignedSet& aligned = gc.demonstrations();
  if (aligned.orientations.empty()) {
    throw std::invalid_argument(
        "critical_orientations: the generalized cylinder was encoded without orientations");
  }
  const Eigen::Index n = gc.sections();
  const Eigen::Index r = trajectory ? trajectory->rows() : n;
  if (trajectory) {
    if (r == 0 || r > n) {
      throw std::invalid_argument("critical_orientations: trajectory has " + std::to_string(r) +
                                  " rows, expected 1.." + std::to_string(n) + " (the sections)");
    }
    if (!trajectory->allFinite()) {
      throw std::invalid_argument("critical_orientations: trajectory has a non-finite value");
    }
  }
  const Eigen::Index offset = n - r;  // waypoint i lies on section offset + i
  CriticalOrientations out;
  const Eigen::Index s_hat = insertion_point(gc, options.window);
  out.insertion = s_hat >= offset ? s_hat - offset : -1;

  std::vector<Eigen::Index>& idx = out.indices;
  switch (options.policy) {
    case CriticalPolicy::Single:
      if (out.insertion >= 0) idx.push_back(out.insertion);
      break;
    case CriticalPolicy::NearPlane: {
      const double nn = options.plane_normal.norm();
      if (!std::isfinite(nn) || nn < 1e-12) {
        throw std::invalid_argument("critical_orientations: plane_normal must be non-zero");
      }
      if (!options.plane_point.allFinite()) {
        throw std::invalid_argument("critical_orientations: plane_point must be finite");
      }
      if (!(options.component_half_diagonal >= 0.0) ||
          !std::isfinite(options.component_half_diagonal)) {
        throw std::invalid_argument(
            "critical_orientations: component_half_diagonal must be >= 0 and finite");
      }
      const Eigen::Vector3d u = options.plane_normal / nn;
      std::vector<Eigen::Index> near;
      for (Eigen::Index i = 0; i < r; ++i) {
        const Eigen::Vector3d p = trajectory ? Eigen::Vector3d(trajectory->row(i).transpose())
                                             : Eigen::Vector3d(gc.axis().row(i).transpose());
        if (std::abs(u.dot(p - options.plane_point)) <= options.component_half_diagonal) {
          near.push_back(i);
        }
      }
      const Eigen::Index count = static_cast<Eigen::Index>(near.size());
      if (options.k > 0 && options.k < count && options.spread == Spread::Adaptive) {
        // The demos' mean at every near-plane waypoint is the reference the keys must follow.
        Quaternions reference = Quaternions::Zero(r, 4);
        for (const Eigen::Index i : near) set_quaternion(reference, i, section_average(aligned, offset + i));
        if (options.anchored_from >= 0) {
          near.erase(std::remove_if(near.begin(), near.end(),
                                    [&](Eigen::Index i) { return i >= options.anchored_from; }),
                     near.end());
        }
        std::vector<Eigen::Index> forced;
        if (out.insertion >= 0) {
          forced.push_back(out.insertion);
          set_quaternion(reference, out.insertion, section_average(aligned, offset + out.insertion));
        }
        idx = place_keys(reference, near, options.k, options.profile_start, options.profile_final,
                         forced);
        out.orientations.resize(static_cast<Eigen::Index>(idx.size()), 4);
        for (std::size_t j = 0; j < idx.size(); ++j) {
          out.orientations.row(static_cast<Eigen::Index>(j)) = reference.row(idx[j]);
        }
        return out;
      }
      if (options.k > 0 && options.k < count) {
        for (Eigen::Index j = 0; j < options.k; ++j) {
          const Eigen::Index at =
              options.k == 1 ? count / 2
                             : static_cast<Eigen::Index>(std::llround(
                                   static_cast<double>(j) * (count - 1) / (options.k - 1)));
          idx.push_back(near[static_cast<std::size_t>(at)]);
        }
      } else {
        idx = near;
      }
      if (out.insertion >= 0) idx.push_back(out.insertion);
      std::sort(idx.begin(), idx.end());
      idx.erase(std::unique(idx.begin(), idx.end()), idx.end());
      break;
    }
    case CriticalPolicy::EverySection:
      idx.resize(static_cast<std::size_t>(r));
      for (Eigen::Index i = 0; i < r; ++i) idx[static_cast<std::size_t>(i)] = i;
      break;
  }
  out.orientations.resize(static_cast<Eigen::Index>(idx.size()), 4);
  for (std::size_t j = 0; j < idx.size(); ++j) {
    set_quaternion(out.orientations, static_cast<Eigen::Index>(j),
                   section_average(aligned, offset + idx[j]));
  }
  return out;
}

/// Departures below this (rad) are rounding, not a turn the keys miss.
constexpr double kKeyTolerance = 1e-7;

std::vector<Eigen::Index> place_keys(const Quaternions& reference,
                                     const std::vector<Eigen::Index>& candidates, Eigen::Index k,
                                     const Eigen::Quaterniond& start, const Eigen::Quaterniond& final,
                                     const std::vector<Eigen::Index>& forced) {
  const Eigen::Index n = reference.rows();
  if (n < 1) throw std::invalid_argument("place_keys: reference has no rows");
  detail::check_range<Eigen::Index>("place_keys", "k", k, 0, kMaxWaypoints);
  auto check = [&](Eigen::Index i, const char* what) {
    if (i < 0 || i >= n) {
      throw std::invalid_argument(std::string("place_keys: ") + what + " index " +
                                  std::to_string(i) + " out of [0, " + std::to_string(n - 1) + "]");
    }
  };
  for (const Eigen::Index i : candidates) check(i, "candidate");
  for (const Eigen::Index i : forced) check(i, "forced");
  // key orientation per waypoint (only where is_key), the ends from start / final.
  std::vector<char> is_key(static_cast<std::size_t>(n), 0);
  std::vector<Eigen::Quaterniond> key(static_cast<std::size_t>(n), Eigen::Quaterniond::Identity());
  auto ref = [&](Eigen::Index i) {
    return unit_arg(quaternion_at(reference, i), "place_keys: reference");
  };
  is_key.front() = 1;
  key.front() = unit_arg(start, "place_keys: start");
  is_key.back() = 1;
  key.back() = unit_arg(final, "place_keys: final");
  std::vector<char> chosen(static_cast<std::size_t>(n), 0);
  for (const Eigen::Index i : forced) {
    is_key[static_cast<std::size_t>(i)] = 1;
    chosen[static_cast<std::size_t>(i)] = 1;
    key[static_cast<std::size_t>(i)] = ref(i);
  }
  std::vector<Eigen::Index> pool(candidates);
  std::sort(pool.begin(), pool.end());
  pool.erase(std::unique(pool.begin(), pool.end()), pool.end());
  std::vector<Eigen::Quaterniond> pool_ref;
  pool_ref.reserve(pool.size());
  for (const Eigen::Index i : pool) pool_ref.push_back(ref(i));
  // Neighbouring keys of a waypoint and the slerp between them there.
  auto profile_at = [&](Eigen::Index i) {
    Eigen::Index a = i, b = i;
    while (!is_key[static_cast<std::size_t>(a)]) --a;
    while (!is_key[static_cast<std::size_t>(b)]) ++b;
    if (a == b) return key[static_cast<std::size_t>(a)];
    const double t = static_cast<double>(i - a) / static_cast<double>(b - a);
    return key[static_cast<std::size_t>(a)].slerp(t, key[static_cast<std::size_t>(b)]);
  };
  std::vector<double> departure(pool.size(), 0.0);
  auto measure = [&](std::size_t j) {
    const Eigen::Index i = pool[j];
    departure[j] = is_key[static_cast<std::size_t>(i)] ? -1.0 : profile_at(i).angularDistance(pool_ref[j]);
  };
  for (std::size_t j = 0; j < pool.size(); ++j) measure(j);
  for (Eigen::Index added = 0; added < k; ++added) {
    const auto best = std::max_element(departure.begin(), departure.end());
    if (best == departure.end() || *best <= kKeyTolerance) break;
    const std::size_t j = static_cast<std::size_t>(best - departure.begin());
    const Eigen::Index i = pool[j];
    is_key[static_cast<std::size_t>(i)] = 1;
    chosen[static_cast<std::size_t>(i)] = 1;
    key[static_cast<std::size_t>(i)] = pool_ref[j];
    // Only the interval between i's neighbouring keys changed.
    Eigen::Index a = i - 1, b = i + 1;
    while (a > 0 && !is_key[static_cast<std::size_t>(a)]) --a;
    while (b < n - 1 && !is_key[static_cast<std::size_t>(b)]) ++b;
    const auto lo = std::lower_bound(pool.begin(), pool.end(), a) - pool.begin();
    const auto hi = std::upper_bound(pool.begin(), pool.end(), b) - pool.begin();
    for (auto m = lo; m < hi; ++m) measure(static_cast<std::size_t>(m));
  }
  std::vector<Eigen::Index> out;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (chosen[static_cast<std::size_t>(i)]) out.push_back(i);
  }
  return out;
}

Quaternions orientation_profile(Eigen::Index n, const Eigen::Quaterniond& start,
                                const CriticalOrientations& critical,
                                const Eigen::Quaterniond& final) {
  detail::check_range<Eigen::Index>("orientation_profile", "n", n, 1, kMaxWaypoints);
  const auto& idx = critical.indices;
  if (static_cast<Eigen::Index>(idx.size()) != critical.orientations.rows()) {
    throw std::invalid_argument("orientation_profile: " + std::to_string(idx.size()) +
                                " indices but " + std::to_string(critical.orientations.rows()) +
                                " orientations");
  }
  std::vector<Eigen::Index> key_at;
  std::vector<Eigen::Quaterniond> key_q;
  key_at.reserve(idx.size() + 2);
  key_q.reserve(idx.size() + 2);
  if (idx.empty() || idx.front() != 0) {
    key_at.push_back(0);
    key_q.push_back(unit_arg(start, "start"));
  }
  for (std::size_t j = 0; j < idx.size(); ++j) {
    if (idx[j] < 0 || idx[j] >= n || (j > 0 && idx[j] <= idx[j - 1])) {
      throw std::invalid_argument("orientation_profile: critical index " + std::to_string(idx[j]) +
                                  " out of [0, " + std::to_string(n - 1) + "] or not increasing");
    }
    key_at.push_back(idx[j]);
    key_q.push_back(unit_arg(quaternion_at(critical.orientations, static_cast<Eigen::Index>(j)),
                             "critical"));
  }
  if (key_at.back() != n - 1) {
    key_at.push_back(n - 1);
    key_q.push_back(unit_arg(final, "final"));
  }
  Quaternions out(n, 4);
  set_quaternion(out, 0, key_q.front());
  for (std::size_t j = 0; j + 1 < key_at.size(); ++j) {
    const Eigen::Index a = key_at[j], b = key_at[j + 1];
    for (Eigen::Index i = a + 1; i <= b; ++i) {
      const double t = static_cast<double>(i - a) / static_cast<double>(b - a);
      set_quaternion(out, i, key_q[j].slerp(t, key_q[j + 1]));
    }
  }
  // Keep consecutive rows in one hemisphere: same rotations, no sign jumps for consumers.
  for (Eigen::Index i = 1; i < n; ++i) {
    if (out.row(i).dot(out.row(i - 1)) < 0.0) out.row(i) = -out.row(i);
  }
  return out;
}

}  // namespace gco
