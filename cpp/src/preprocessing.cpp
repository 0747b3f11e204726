#include "gco/preprocessing.hpp"

#include "bounds.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace gco {

namespace {

Eigen::Quaterniond quat(const Quaternions& q, Eigen::Index i) {
  return quaternion_at(q, i).normalized();
}

void check_tolerance(double value, const char* function, const char* name) {
  if (!std::isfinite(value) || value < 0.0) {
    throw std::invalid_argument(std::string(function) + ": " + name +
                                " must be finite and >= 0, got " + std::to_string(value));
  }
}

// Demonstration::validate accepts any finite value; squared distances and time spans must also
// stay finite, so coordinates are bounded far beyond any worksite (and epoch times in seconds).
constexpr double kMaxCoordinate = 1e12;  // metres
constexpr double kMaxTime = 1e15;        // seconds

void check_demo(const Demonstration& demo, const std::string& function) {
  demo.validate();
  const std::string prefix = function.empty() ? std::string() : function + ": ";
  if (demo.positions.cwiseAbs().maxCoeff() > kMaxCoordinate) {
    throw std::invalid_argument(prefix + "a position coordinate exceeds 1e12 m in magnitude");
  }
  if (demo.time.cwiseAbs().maxCoeff() > kMaxTime) {
    throw std::invalid_argument(prefix + "a time exceeds 1e15 s in magnitude");
  }
}

constexpr double kPi = 3.14159265358979323846;

// d / eps with d / 0 = inf for d > 0 (a zero tolerance keeps every departure).
double ratio(double d, double eps) {
  if (eps > 0.0) return d / eps;
  return d > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
}

// Linear interpolation of positions and time, slerp of orientations, at index i + f.
void interpolate_into(const Demonstration& demo, Eigen::Index i, double f, Demonstration& out,
                      Eigen::Index k) {
  if (f <= 0.0 || i + 1 >= demo.size()) {
    out.time(k) = demo.time(i);
    out.positions.row(k) = demo.positions.row(i);
    set_quaternion(out.orientations, k, quat(demo.orientations, i));
    return;
  }
  out.time(k) = (1.0 - f) * demo.time(i) + f * demo.time(i + 1);
  out.positions.row(k) = (1.0 - f) * demo.positions.row(i) + f * demo.positions.row(i + 1);
  set_quaternion(out.orientations, k,
                 quat(demo.orientations, i).slerp(f, quat(demo.orientations, i + 1)).normalized());
}

// Flip signs so consecutive quaternions lie in the same hemisphere (same rotations).
void make_sign_continuous(Quaternions& q) {
  for (Eigen::Index i = 1; i < q.rows(); ++i) {
    if (q.row(i).dot(q.row(i - 1)) < 0.0) q.row(i) = -q.row(i);
  }
}

}  // namespace

double rotation_angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  // For unit quaternions at half-angle phi apart, |a - b| = 2 sin(phi / 2) and
  // |a + b| = 2 cos(phi / 2); atan2 of the two stays accurate near 0 where acos does not.
  const Eigen::Vector4d u = a.coeffs();
  const Eigen::Vector4d v = u.dot(b.coeffs()) < 0.0 ? Eigen::Vector4d(-b.coeffs())
                                                    : Eigen::Vector4d(b.coeffs());
  return 4.0 * std::atan2((u - v).norm(), (u + v).norm());
}

// ------------------------------------------------------------------------------- smoothing
namespace {

// Cholesky factor of the symmetric pentadiagonal A = I + λ DᵀD, D the second difference
// (rows [1 -2 1], n − 2 of them: no boundary condition, so straight ends are not bent). Rows of
// the lower factor: diag d0(i), L(i, i-1) = d1(i), L(i, i-2) = d2(i).
struct PentaFactor {
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::VectorXd d0, d1, d2;

  PentaFactor(Eigen::Index n, double lambda) : d0(n), d1(n), d2(n) {
    Eigen::VectorXd a0 = Eigen::VectorXd::Ones(n), a1 = Eigen::VectorXd::Zero(n),
                    a2 = Eigen::VectorXd::Zero(n);  // A(i,i), A(i,i-1), A(i,i-2)
    const double c[3] = {1.0, -2.0, 1.0};
    for (Eigen::Index r = 0; r + 2 < n; ++r) {
      for (int a = 0; a < 3; ++a) {
        a0(r + a) += lambda * c[a] * c[a];
        for (int b = 0; b < a; ++b) (a - b == 1 ? a1 : a2)(r + a) += lambda * c[a] * c[b];
      }
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      d2(i) = i >= 2 ? a2(i) / d0(i - 2) : 0.0;
      d1(i) = i >= 1 ? (a1(i) - (i >= 2 ? d2(i) * d1(i - 1) : 0.0)) / d0(i - 1) : 0.0;
      d0(i) = std::sqrt(std::max(a0(i) - d1(i) * d1(i) - d2(i) * d2(i), 1e-300));
    }
  }

  // Solves A x = y for every column of y, in place. Row by row over all columns at once: the
  // columns are independent chains, so their latencies overlap.
  void solve(Eigen::MatrixXd& y) const {
    const Eigen::Index n = d0.size(), cols = y.cols();
    const Eigen::ArrayXd inv = d0.array().inverse();
    RowMatrix x = y;
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index c = 0; c < cols; ++c) {
        double v = x(i, c);
        if (i >= 1) v -= d1(i) * x(i - 1, c);
        if (i >= 2) v -= d2(i) * x(i - 2, c);
        x(i, c) = v * inv(i);
      }
    }
    for (Eigen::Index i = n - 1; i >= 0; --i) {
      for (Eigen::Index c = 0; c < cols; ++c) {
        double v = x(i, c);
        if (i + 1 < n) v -= d1(i + 1) * x(i + 1, c);
        if (i + 2 < n) v -= d2(i + 2) * x(i + 2, c);
        x(i, c) = v * inv(i);
      }
    }
    y = x;
  }
};

// Whittaker smoothing of the columns of y with one λ per column group (groups[g] columns from
// the left, in order), each chosen by GCV on [1e-4, lambda_max]; one factorisation per λ serves
// every group. Returns the λ of each group (0: left unchanged); y is overwritten.
std::vector<double> whittaker_gcv(Eigen::MatrixXd& y, const std::vector<Eigen::Index>& groups,
                                  double lambda_max) {
  const Eigen::Index n = y.rows();
  constexpr double kLambdaMin = 1e-4;
  std::vector<double> chosen(groups.size(), 0.0);
  if (n < 5 || !(lambda_max > kLambdaMin)) return chosen;
  // tr H from the eigenvalues μ_k² of the reflecting-end Laplacian squared (the DCT-II
  // diagonalises it): it differs from DᵀD only in the two boundary rows, which changes tr H by
  // O(1) against n − tr H in the hundreds. O(n) per λ instead of a selected inverse.
  Eigen::ArrayXd mu2(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double mu = 2.0 - 2.0 * std::cos(kPi * static_cast<double>(k) / static_cast<double>(n));
    mu2(k) = mu * mu;
  }
  constexpr int kGrid = 28;
  const double lo = std::log(kLambdaMin), hi = std::log(lambda_max);
  std::vector<double> best_score(groups.size(), std::numeric_limits<double>::infinity());
  Eigen::MatrixXd best = y, trial;
  for (int g = 0; g < kGrid; ++g) {
    const double lambda = std::exp(lo + (hi - lo) * g / (kGrid - 1));
    trial = y;
    PentaFactor(n, lambda).solve(trial);
    const double dof = static_cast<double>(n) - (1.0 / (1.0 + lambda * mu2)).sum();
    Eigen::Index col = 0;
    for (std::size_t k = 0; k < groups.size(); ++k) {
      const Eigen::Index w = groups[k];
      const double rss = (trial.middleCols(col, w) - y.middleCols(col, w)).squaredNorm();
      const double score = static_cast<double>(n) * rss / (dof * dof);
      if (score < best_score[k]) {
        best_score[k] = score;
        chosen[k] = lambda;
        best.middleCols(col, w) = trial.middleCols(col, w);
      }
      col += w;
    }
  }
  y = std::move(best);
  return chosen;
}

}  // namespace

Smoothed smooth(const Demonstration& demo, double max_period) {
  check_demo(demo, "smooth");
  if (!std::isfinite(max_period)) {
    throw std::invalid_argument("smooth: max_period must be finite");
  }
  Smoothed out;
  out.demo = demo;
  const Eigen::Index n = demo.size();
  if (n < 5 || max_period <= 0.0) return out;
  // Half-gain period of the smoother: 2π λ^{1/4} samples, capped at max_period seconds.
  Eigen::VectorXd dt = demo.time.tail(n - 1) - demo.time.head(n - 1);
  std::nth_element(dt.data(), dt.data() + dt.size() / 2, dt.data() + dt.size());
  const double period_samples = max_period / dt(dt.size() / 2);
  const double lambda_max = std::pow(period_samples / (2.0 * kPi), 4.0);

  Quaternions q = demo.orientations;
  for (Eigen::Index i = 0; i < n; ++i) q.row(i).normalize();
  make_sign_continuous(q);
  Eigen::MatrixXd y(n, 7);
  y << demo.positions, q;
  const std::vector<double> lambda = whittaker_gcv(y, {3, 4}, lambda_max);
  out.strength_position = lambda[0];
  out.strength_orientation = lambda[1];
  out.demo.positions = y.leftCols(3);
  out.rms_position = std::sqrt((out.demo.positions - demo.positions).rowwise().squaredNorm().mean());
  Quaternions qs = y.rightCols(4);
  double sum2 = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double norm = qs.row(i).norm();
    // A chordal mean of rotations less than 180° apart never vanishes; keep the raw sample if
    // it ever did.
    if (norm > 1e-6) qs.row(i) /= norm; else qs.row(i) = q.row(i);
    const double a = rotation_angle(quaternion_at(q, i),
                                    Eigen::Quaterniond(qs(i, 3), qs(i, 0), qs(i, 1), qs(i, 2)));
    sum2 += a * a;
  }
  out.demo.orientations = qs;
  out.rms_angle = std::sqrt(sum2 / static_cast<double>(n));
  return out;
}

// ------------------------------------------------------------------------------------- RDP
std::vector<Eigen::Index> rdp_keypoints(const Demonstration& demo, double eps_position,
                                        double eps_angle) {
  check_demo(demo, "rdp_keypoints");
  check_tolerance(eps_position, "rdp_keypoints", "eps_position");
  check_tolerance(eps_angle, "rdp_keypoints", "eps_angle");
  const Eigen::Index n = demo.size();
  std::vector<char> keep(static_cast<std::size_t>(n), 0);
  keep.front() = keep.back() = 1;

  // Explicit stack instead of recursion: a 100k-sample demo must not overflow the call stack.
  std::vector<std::pair<Eigen::Index, Eigen::Index>> stack{{0, n - 1}};
  while (!stack.empty()) {
    const auto [lo, hi] = stack.back();
    stack.pop_back();
    if (hi - lo < 2) continue;
    const Eigen::Vector3d a = demo.positions.row(lo).transpose();
    const Eigen::Vector3d chord = demo.positions.row(hi).transpose() - a;
    const double length2 = chord.squaredNorm();
    const bool use_projection = std::sqrt(length2) > eps_position && length2 > 0.0;
    const Eigen::Quaterniond qa = quat(demo.orientations, lo);
    const Eigen::Quaterniond qb = quat(demo.orientations, hi);
    const double ta = demo.time(lo), duration = demo.time(hi) - demo.time(lo);

    double best_score = -1.0;
    Eigen::Index best = -1;
    for (Eigen::Index k = lo + 1; k < hi; ++k) {
      const Eigen::Vector3d rel = demo.positions.row(k).transpose() - a;
      const double u = length2 > 0.0 ? std::clamp(rel.dot(chord) / length2, 0.0, 1.0) : 0.0;
      const double d_position = (rel - u * chord).norm();
      const double s = use_projection ? u : (demo.time(k) - ta) / duration;
      const double d_angle = rotation_angle(quat(demo.orientations, k), qa.slerp(s, qb));
      const double score = std::max(ratio(d_position, eps_position), ratio(d_angle, eps_angle));
      if (score > best_score) {
        best_score = score;
        best = k;
      }
    }
    if (best_score > 1.0) {
      keep[static_cast<std::size_t>(best)] = 1;
      stack.emplace_back(best, hi);
      stack.emplace_back(lo, best);
    }
  }
  std::vector<Eigen::Index> out;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (keep[static_cast<std::size_t>(i)]) out.push_back(i);
  }
  return out;
}

// ------------------------------------------------------------------------------ idle runs
Demonstration remove_idle(const Demonstration& demo, double idle_position, double idle_angle) {
  check_demo(demo, "remove_idle");
  check_tolerance(idle_position, "remove_idle", "idle_position");
  check_tolerance(idle_angle, "remove_idle", "idle_angle");
  const Eigen::Index n = demo.size();
  std::vector<Eigen::Index> kept{0};
  for (Eigen::Index i = 1; i < n; ++i) {
    const Eigen::Index last = kept.back();
    const bool moved =
        (demo.positions.row(i) - demo.positions.row(last)).norm() > idle_position ||
        rotation_angle(quat(demo.orientations, i), quat(demo.orientations, last)) > idle_angle;
    if (moved) kept.push_back(i);
  }
  if (kept.size() < 2) kept.push_back(n - 1);  // a fully idle demo still spans its time

  Demonstration out;
  const auto k = static_cast<Eigen::Index>(kept.size());
  out.time.resize(k);
  out.positions.resize(k, 3);
  out.orientations.resize(k, 4);
  for (Eigen::Index r = 0; r < k; ++r) {
    const Eigen::Index i = kept[static_cast<std::size_t>(r)];
    out.time(r) = demo.time(i);
    out.positions.row(r) = demo.positions.row(i);
    out.orientations.row(r) = demo.orientations.row(i);
  }
  return out;
}

// ----------------------------------------------------------------------------- resampling
Demonstration resample(const Demonstration& demo, Eigen::Index n,
                       const std::vector<Eigen::Index>& keypoints, double angle_scale) {
  check_demo(demo, "resample");
  detail::check_range<Eigen::Index>("resample", "n", n, 2, kMaxResampleSamples);
  if (!std::isfinite(angle_scale) || angle_scale < 0.0) {
    throw std::invalid_argument("resample: angle_scale must be finite and >= 0, got " +
                                std::to_string(angle_scale));
  }
  const Eigen::Index raw = demo.size();
  std::vector<Eigen::Index> keys{0, raw - 1};
  for (const Eigen::Index k : keypoints) {
    if (k < 0 || k >= raw) {
      throw std::invalid_argument("resample: key point " + std::to_string(k) +
                                  " is out of range [0, " + std::to_string(raw) + ")");
    }
    keys.push_back(k);
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  const auto segments = static_cast<Eigen::Index>(keys.size()) - 1;
  if (n < segments + 1) {
    throw std::invalid_argument("resample: n = " + std::to_string(n) + " is smaller than the " +
                                std::to_string(segments + 1) + " key points (incl. ends)");
  }

  // Cumulative arc length in pose space: metres plus angle_scale metres per radian.
  Eigen::VectorXd s(raw);
  s(0) = 0.0;
  for (Eigen::Index i = 1; i < raw; ++i) {
    s(i) = s(i - 1) + (demo.positions.row(i) - demo.positions.row(i - 1)).norm() +
           angle_scale * rotation_angle(quat(demo.orientations, i),
                                        quat(demo.orientations, i - 1));
  }
  if (!std::isfinite(s(raw - 1))) {
    throw std::invalid_argument("resample: arc length overflows (angle_scale too large)");
  }
  // A segment of zero arc length (pure stillness, or rotation with angle_scale 0) is
  // parameterised by time instead, so its samples stay distinct and ordered.
  const bool all_still = !(s(raw - 1) > 0.0);
  auto param = [&](Eigen::Index i, bool by_time) { return by_time ? demo.time(i) : s(i); };
  std::vector<double> length(static_cast<std::size_t>(segments));
  std::vector<bool> by_time(static_cast<std::size_t>(segments));
  for (Eigen::Index g = 0; g < segments; ++g) {
    const Eigen::Index a = keys[static_cast<std::size_t>(g)];
    const Eigen::Index b = keys[static_cast<std::size_t>(g) + 1];
    const bool t = !(s(b) - s(a) > 0.0);
    by_time[static_cast<std::size_t>(g)] = t;
    // Intervals are shared by arc length; only when everything is still does time decide.
    length[static_cast<std::size_t>(g)] =
        all_still ? demo.time(b) - demo.time(a) : (t ? 0.0 : s(b) - s(a));
  }

  // Every segment needs one interval; each extra one goes to the segment whose spacing is
  // currently the longest (greedy, which minimises the largest spacing). Ties: earliest segment.
  std::vector<Eigen::Index> intervals(static_cast<std::size_t>(segments), 1);
  {
    using Entry = std::pair<double, Eigen::Index>;  // (spacing, -segment) for earliest-first ties
    auto cmp = [](const Entry& x, const Entry& y) {
      return x.first < y.first || (x.first == y.first && x.second < y.second);
    };
    std::vector<Entry> heap;
    heap.reserve(static_cast<std::size_t>(segments));
    for (Eigen::Index g = 0; g < segments; ++g) {
      heap.emplace_back(length[static_cast<std::size_t>(g)], -g);
    }
    std::make_heap(heap.begin(), heap.end(), cmp);
    for (Eigen::Index extra = n - 1 - segments; extra > 0; --extra) {
      std::pop_heap(heap.begin(), heap.end(), cmp);
      const Eigen::Index g = -heap.back().second;
      auto& q = intervals[static_cast<std::size_t>(g)];
      ++q;
      heap.back().first = length[static_cast<std::size_t>(g)] / static_cast<double>(q);
      std::push_heap(heap.begin(), heap.end(), cmp);
    }
  }

  Demonstration out;
  out.time.resize(n);
  out.positions.resize(n, 3);
  out.orientations.resize(n, 4);
  Eigen::Index k = 0;
  for (Eigen::Index g = 0; g < segments; ++g) {
    const Eigen::Index a = keys[static_cast<std::size_t>(g)];
    const Eigen::Index b = keys[static_cast<std::size_t>(g) + 1];
    const bool t = by_time[static_cast<std::size_t>(g)];
    const Eigen::Index q = intervals[static_cast<std::size_t>(g)];
    const double u0 = param(a, t), u1 = param(b, t);
    interpolate_into(demo, a, 0.0, out, k++);  // the key point itself
    Eigen::Index i = a;
    for (Eigen::Index r = 1; r < q; ++r) {
      const double target = u0 + (u1 - u0) * static_cast<double>(r) / static_cast<double>(q);
      while (i + 1 < b && param(i + 1, t) < target) ++i;
      const double span = param(i + 1, t) - param(i, t);
      const double f = span > 0.0 ? std::clamp((target - param(i, t)) / span, 0.0, 1.0) : 0.0;
      interpolate_into(demo, i, f, out, k++);
    }
  }
  interpolate_into(demo, raw - 1, 0.0, out, k++);
  make_sign_continuous(out.orientations);
  return out;
}

// ------------------------------------------------------------------------------ alignment
namespace {

// The demo warped onto the reference by the DTW path r (reference first in r when ref_first):
// reference index j takes the demo at the fractional index (lo + hi) / 2 of its matched run.
void warp_onto(const Demonstration& demo, const DtwResult& r, bool ref_first, Eigen::Index n,
               Positions& positions, Quaternions& orientations) {
  std::vector<Eigen::Index> lo(static_cast<std::size_t>(n), std::numeric_limits<Eigen::Index>::max());
  std::vector<Eigen::Index> hi(static_cast<std::size_t>(n), -1);
  for (const auto& [x, y] : r.path) {
    const Eigen::Index j = ref_first ? x : y;  // reference index
    const Eigen::Index i = ref_first ? y : x;  // demo index
    auto& l = lo[static_cast<std::size_t>(j)];
    auto& h = hi[static_cast<std::size_t>(j)];
    l = std::min(l, i);
    h = std::max(h, i);
  }
  Demonstration aligned;
  aligned.time.resize(n);
  aligned.positions.resize(n, 3);
  aligned.orientations.resize(n, 4);
  for (Eigen::Index j = 0; j < n; ++j) {
    // The path visits every reference index, so [lo, hi] is never empty.
    const Eigen::Index l = lo[static_cast<std::size_t>(j)];
    const Eigen::Index h = hi[static_cast<std::size_t>(j)];
    const Eigen::Index base = (l + h) / 2;
    const double f = ((l + h) % 2 == 0) ? 0.0 : 0.5;
    interpolate_into(demo, base, f, aligned, j);
  }
  make_sign_continuous(aligned.orientations);
  positions = std::move(aligned.positions);
  orientations = std::move(aligned.orientations);
}

void check_resampled(const std::vector<Demonstration>& resampled, Eigen::Index band) {
  if (resampled.empty()) throw std::invalid_argument("align: no demonstrations");
  detail::check_range<std::size_t>("align", "demonstrations", resampled.size(), 1,
                                   kMaxDemonstrations);
  detail::check_optional_range("align: band", band, kMaxDtwBand);
  const Eigen::Index n = resampled.front().size();
  for (std::size_t k = 0; k < resampled.size(); ++k) {
    const auto& d = resampled[k];
    if (d.size() != n || d.orientations.rows() != n) {
      throw std::invalid_argument("align: demonstration " + std::to_string(k) + " has " +
                                  std::to_string(d.size()) + " positions and " +
                                  std::to_string(d.orientations.rows()) +
                                  " orientations; expected " + std::to_string(n) +
                                  " of each (resample first)");
    }
    if (n == 0) throw std::invalid_argument("align: demonstrations are empty");
  }
}

// DTW results of the pairs (i < j) of a set, computed on demand and kept.
class PairTable {
 public:
  PairTable(const std::vector<Demonstration>& demos, Eigen::Index band)
      : demos_(demos), band_(band), table_(demos.size() * demos.size()),
        have_(demos.size() * demos.size(), 0) {}

  const DtwResult& get(std::size_t i, std::size_t j) {  // i != j; the path has i's index first
    const std::size_t a = std::min(i, j), b = std::max(i, j);
    const std::size_t at = a * demos_.size() + b;
    if (!have_[at]) {
      table_[at] = dtw(demos_[a].positions, demos_[b].positions, band_);
      have_[at] = 1;
    }
    return table_[at];
  }

 private:
  const std::vector<Demonstration>& demos_;
  Eigen::Index band_;
  std::vector<DtwResult> table_;
  std::vector<char> have_;
};

// The medoid of `members` (least total DTW cost to the others), or the first with fewer than 3.
std::size_t medoid_of(const std::vector<std::size_t>& members, PairTable& pairs) {
  if (members.size() < 3) return members.front();
  std::size_t best = members.front();
  double best_total = std::numeric_limits<double>::infinity();
  for (const std::size_t i : members) {
    double total = 0.0;
    for (const std::size_t j : members) {
      if (j != i) total += pairs.get(i, j).cost;
    }
    if (total < best_total) {
      best_total = total;
      best = i;
    }
  }
  return best;
}

AlignedSet align_members(const std::vector<Demonstration>& resampled,
                         const std::vector<std::size_t>& members, std::size_t ref,
                         PairTable& pairs, std::vector<double>* costs) {
  const Eigen::Index n = resampled.front().size();
  AlignedSet out;
  out.positions.resize(members.size());
  out.orientations.resize(members.size());
  for (std::size_t slot = 0; slot < members.size(); ++slot) {
    const std::size_t k = members[slot];
    if (k == ref) {
      out.positions[slot] = resampled[k].positions;
      out.orientations[slot] = resampled[k].orientations;
      if (costs) (*costs)[k] = 0.0;
      continue;
    }
    const DtwResult& r = pairs.get(ref, k);
    if (costs) (*costs)[k] = r.cost;
    warp_onto(resampled[k], r, ref < k, n, out.positions[slot], out.orientations[slot]);
  }
  return out;
}

}  // namespace

AlignedSet align(const std::vector<Demonstration>& resampled, AlignmentReference reference,
                 Eigen::Index band, std::vector<double>* costs, Eigen::Index* reference_index) {
  check_resampled(resampled, band);
  std::vector<std::size_t> members(resampled.size());
  for (std::size_t k = 0; k < members.size(); ++k) members[k] = k;
  PairTable pairs(resampled, band);
  // With two demos both are medoids; take the first, as for First.
  const std::size_t ref =
      reference == AlignmentReference::Medoid ? medoid_of(members, pairs) : std::size_t{0};
  if (costs) costs->assign(resampled.size(), 0.0);
  AlignedSet out = align_members(resampled, members, ref, pairs, costs);
  if (reference_index) *reference_index = static_cast<Eigen::Index>(ref);
  return out;
}

// ------------------------------------------------------------------------ robust consensus
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t h = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h), v.end());
  const double upper = v[h];
  if (v.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h)));
}

std::string format_m(double metres) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.4f m", metres);
  return buf;
}

struct Consensus {
  std::vector<double> path, end;  // per input demo, over the current members
};

// Score (a): mean pose distance along the DTW path; (b): distance between final poses. Both
// count orientation at angle_scale metres per radian. Each demo's score is the median over
// the other members.
Consensus consensus(const std::vector<Demonstration>& resampled,
                    const std::vector<std::size_t>& members, PairTable& pairs,
                    double angle_scale) {
  const std::size_t m = resampled.size();
  const Eigen::Index n = resampled.front().size();
  Consensus c{std::vector<double>(m, 0.0), std::vector<double>(m, 0.0)};
  for (const std::size_t i : members) {
    std::vector<double> path, end;
    for (const std::size_t j : members) {
      if (j == i) continue;
      const DtwResult& r = pairs.get(i, j);
      const bool i_first = i < j;
      double angles = 0.0;
      for (const auto& [x, y] : r.path) {
        const Eigen::Index a = i_first ? x : y, b = i_first ? y : x;
        angles += rotation_angle(quat(resampled[i].orientations, a),
                                 quat(resampled[j].orientations, b));
      }
      path.push_back((r.cost + angle_scale * angles) / static_cast<double>(r.path.size()));
      end.push_back((resampled[i].positions.row(n - 1) - resampled[j].positions.row(n - 1)).norm() +
                    angle_scale * rotation_angle(quat(resampled[i].orientations, n - 1),
                                                 quat(resampled[j].orientations, n - 1)));
    }
    c.path[i] = median(path);
    c.end[i] = median(end);
  }
  return c;
}

// The outlier threshold of one score over the members: median + max(z·1.4826·MAD, ratio·median,
// floor).
double outlier_limit(const std::vector<double>& score, const std::vector<std::size_t>& members,
                     const PreprocessOptions& o, double ratio, double floor, double* med) {
  std::vector<double> v;
  for (const std::size_t i : members) v.push_back(score[i]);
  const double mid = median(v);
  for (double& x : v) x = std::abs(x - mid);
  const double mad = 1.4826 * median(v);
  *med = mid;
  return mid + std::max({o.outlier_threshold * mad, ratio * mid, floor});
}

// Drops the worst outlier while more than min_demonstrations remain; records why.
void reject_outliers(const std::vector<Demonstration>& resampled, std::vector<std::size_t>& members,
                     PairTable& pairs, const PreprocessOptions& o, PreprocessReport& report) {
  Consensus c = consensus(resampled, members, pairs, o.angle_scale);
  while (members.size() > static_cast<std::size_t>(o.min_demonstrations)) {
    double path_med = 0, end_med = 0;
    const double path_limit = outlier_limit(c.path, members, o, o.outlier_path_ratio,
                                           o.outlier_path_floor, &path_med);
    const double end_limit = outlier_limit(c.end, members, o, o.outlier_ratio,
                                          o.outlier_end_floor, &end_med);
    double worst = 1.0;
    std::size_t at = members.size();
    bool by_end = false;
    for (std::size_t slot = 0; slot < members.size(); ++slot) {
      const std::size_t i = members[slot];
      if (std::find(o.trusted.begin(), o.trusted.end(), static_cast<Eigen::Index>(i)) !=
          o.trusted.end()) {
        continue;
      }
      const double rp = c.path[i] / path_limit, re = c.end[i] / end_limit;
      if (std::max(rp, re) > worst) {
        worst = std::max(rp, re);
        at = slot;
        by_end = re >= rp;
      }
    }
    if (at == members.size()) break;
    const std::size_t i = members[at];
    report.dropped.push_back(static_cast<Eigen::Index>(i));
    report.drop_reasons.push_back(
        "demonstration " + std::to_string(i) + " dropped as an outlier: " +
        (by_end ? "its final pose is " + format_m(c.end[i]) +
                      " from the others' (median of the set " + format_m(end_med) +
                      ", limit " + format_m(end_limit) + ")"
                : "its path is on average " + format_m(c.path[i]) +
                      " from the others' (median of the set " + format_m(path_med) +
                      ", limit " + format_m(path_limit) + ")"));
    members.erase(members.begin() + static_cast<std::ptrdiff_t>(at));
    c = consensus(resampled, members, pairs, o.angle_scale);
  }
  report.path_score = c.path;
  report.end_score = c.end;
}

// Warnings (and the error beyond max_disagreement) on how far the members' final poses lie from
// their median position and chordal-mean orientation.
void check_agreement(const std::vector<Demonstration>& resampled,
                     const std::vector<std::size_t>& members, const PreprocessOptions& o,
                     PreprocessReport& report) {
  const Eigen::Index n = resampled.front().size();
  Eigen::Vector3d mid;
  for (int c = 0; c < 3; ++c) {
    std::vector<double> v;
    for (const std::size_t i : members) v.push_back(resampled[i].positions(n - 1, c));
    mid(c) = median(v);
  }
  Eigen::Vector4d mean = Eigen::Vector4d::Zero();
  const Eigen::Vector4d first = quat(resampled[members.front()].orientations, n - 1).coeffs();
  for (const std::size_t i : members) {
    const Eigen::Vector4d q = quat(resampled[i].orientations, n - 1).coeffs();
    mean += q.dot(first) < 0 ? Eigen::Vector4d(-q) : q;
  }
  const Eigen::Quaterniond q_mid(Eigen::Vector4d(mean.normalized()));
  double far = 0, turned = 0;
  std::size_t far_i = members.front(), turned_i = members.front();
  for (const std::size_t i : members) {
    const double d = (resampled[i].positions.row(n - 1).transpose() - mid).norm();
    const double a = rotation_angle(quat(resampled[i].orientations, n - 1), q_mid);
    if (d > far) far = d, far_i = i;
    if (a > turned) turned = a, turned_i = i;
  }
  // Two demos are no consensus to disagree with (and no cylinder): warnings only.
  if (o.max_disagreement > 0 && far > o.max_disagreement && members.size() >= 3) {
    throw std::invalid_argument(
        "preprocess: demonstration " + std::to_string(far_i) + " ends " + format_m(far) +
        " from the median end of the kept demonstrations (limit " + format_m(o.max_disagreement) +
        "): they cannot all be demonstrations of one target, and no consensus of " +
        std::to_string(o.min_demonstrations) + " or more agrees" +
        (report.dropped.empty() ? std::string()
                                : " (already dropped: " + std::to_string(report.dropped.size()) +
                                      ")"));
  }
  if (far > o.end_tolerance) {
    report.warnings.push_back("the demonstrations disagree at the seat: demonstration " +
                              std::to_string(far_i) + " ends " + format_m(far) +
                              " from their median end, more than the opening allows (" +
                              format_m(o.end_tolerance) + ")");
  }
  if (turned > o.end_angle_tolerance) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "the demonstrations disagree at the seat: demonstration %zu ends turned %.2f deg "
                  "from their mean orientation (tolerance %.2f deg)",
                  turned_i, turned * 180.0 / kPi, o.end_angle_tolerance * 180.0 / kPi);
    report.warnings.emplace_back(buf);
  }
}

}  // namespace

// ----------------------------------------------------------------------------- pipeline
Preprocessed preprocess(const std::vector<Demonstration>& demos, const PreprocessOptions& options) {
  if (demos.empty()) throw std::invalid_argument("preprocess: no demonstrations");
  detail::check_range<std::size_t>("preprocess", "demonstrations", demos.size(), 1,
                                   kMaxDemonstrations);
  options.check();
  for (std::size_t k = 0; k < demos.size(); ++k) {
    try {
      check_demo(demos[k], "");
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("preprocess: demonstration " + std::to_string(k) + ": " +
                                  e.what());
    }
  }

  Preprocessed result;
  PreprocessReport& report = result.report;
  const auto cap = std::max<std::size_t>(2, static_cast<std::size_t>(options.samples / 2));
  std::vector<Demonstration> resampled;
  resampled.reserve(demos.size());
  for (const auto& raw : demos) {
    Smoothed smoothed;
    if (options.smooth) {
      smoothed = smooth(raw, options.smoothing_max_period);
    } else {
      smoothed.demo = raw;
    }
    const Demonstration& demo = smoothed.demo;
    report.smoothing_position.push_back(smoothed.strength_position);
    report.smoothing_orientation.push_back(smoothed.strength_orientation);
    report.noise_position.push_back(smoothed.rms_position);
    report.noise_angle.push_back(smoothed.rms_angle);
    const Demonstration still_removed =
        remove_idle(demo, options.idle_position, options.idle_angle);
    double eps_p = options.eps_position, eps_a = options.eps_angle;
    std::vector<Eigen::Index> keys = rdp_keypoints(still_removed, eps_p, eps_a);
    // Noisier data than the tolerances would pin nearly every sample; coarsen until at most
    // n / 2 key points remain (a tolerance below 1e-6 first becomes 1e-6 so doubling acts quickly).
    while (keys.size() > cap) {
      eps_p = std::max(eps_p, 1e-6);  // from 5e-324, doubling alone would take ~1000 rounds
      eps_a = std::max(eps_a, 1e-6);
      eps_p *= 2.0;
      eps_a *= 2.0;
      keys = rdp_keypoints(still_removed, eps_p, eps_a);
    }
    report.raw_samples.push_back(demo.size());
    report.idle_removed.push_back(demo.size() - still_removed.size());
    report.keypoints.push_back(static_cast<Eigen::Index>(keys.size()));
    report.eps_position_used.push_back(eps_p);
    report.eps_angle_used.push_back(eps_a);
    resampled.push_back(resample(still_removed, options.samples, keys, options.angle_scale));
  }

  const std::size_t m = resampled.size();
  std::vector<std::size_t> members(m);
  for (std::size_t k = 0; k < m; ++k) members[k] = k;
  PairTable pairs(resampled, options.band);
  report.path_score.assign(m, 0.0);
  report.end_score.assign(m, 0.0);
  if (options.reject_outliers && m > static_cast<std::size_t>(options.min_demonstrations)) {
    reject_outliers(resampled, members, pairs, options, report);
  }
  if (m >= 2) check_agreement(resampled, members, options, report);
  const std::size_t ref = options.reference == AlignmentReference::Medoid
                              ? medoid_of(members, pairs)
                              : members.front();
  report.dtw_costs.assign(m, 0.0);
  result.aligned = align_members(resampled, members, ref, pairs, &report.dtw_costs);
  for (const Eigen::Index k : report.dropped) {
    report.dtw_costs[static_cast<std::size_t>(k)] = pairs.get(ref, static_cast<std::size_t>(k)).cost;
  }
  report.reference = static_cast<Eigen::Index>(ref);
  for (const std::size_t k : members) report.kept.push_back(static_cast<Eigen::Index>(k));
  return result;
}

}  // namespace gco
