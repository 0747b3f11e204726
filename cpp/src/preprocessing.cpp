#include "gco/preprocessing.hpp"

#include <algorithm>
#include <cmath>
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
  if (std::isnan(value) || value < 0.0) {
    throw std::invalid_argument(std::string(function) + ": " + name +
                                " must be >= 0, got " + std::to_string(value));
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
  if (n < 2) throw std::invalid_argument("resample: n must be >= 2, got " + std::to_string(n));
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
AlignedSet align(const std::vector<Demonstration>& resampled, AlignmentReference reference,
                 Eigen::Index band, std::vector<double>* costs, Eigen::Index* reference_index) {
  if (resampled.empty()) throw std::invalid_argument("align: no demonstrations");
  const Eigen::Index n = resampled.front().size();
  const std::size_t m = resampled.size();
  for (std::size_t k = 0; k < m; ++k) {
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

  // DTW of every pair needed: all pairs for the medoid, reference-vs-rest for First.
  std::vector<std::vector<DtwResult>> pair(m, std::vector<DtwResult>(m));
  std::vector<std::vector<bool>> have(m, std::vector<bool>(m, false));
  auto run = [&](std::size_t i, std::size_t j) {  // i < j
    pair[i][j] = dtw(resampled[i].positions, resampled[j].positions, band);
    have[i][j] = true;
  };
  std::size_t ref = 0;
  if (reference == AlignmentReference::Medoid && m > 2) {
    std::vector<double> total(m, 0.0);
    for (std::size_t i = 0; i < m; ++i) {
      for (std::size_t j = i + 1; j < m; ++j) {
        run(i, j);
        total[i] += pair[i][j].cost;
        total[j] += pair[i][j].cost;
      }
    }
    ref = static_cast<std::size_t>(std::min_element(total.begin(), total.end()) - total.begin());
  } else {
    // With two demos both are medoids; take the first, as for First.
    for (std::size_t k = 1; k < m; ++k) run(0, k);
  }

  AlignedSet out;
  out.positions.resize(m);
  out.orientations.resize(m);
  if (costs) costs->assign(m, 0.0);
  std::vector<Eigen::Index> lo(static_cast<std::size_t>(n)), hi(static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < m; ++k) {
    const auto& demo = resampled[k];
    if (k == ref) {
      out.positions[k] = demo.positions;
      out.orientations[k] = demo.orientations;
      continue;
    }
    const bool ref_first = ref < k;
    const DtwResult& r = ref_first ? pair[ref][k] : pair[k][ref];
    if (costs) (*costs)[k] = r.cost;
    std::fill(lo.begin(), lo.end(), std::numeric_limits<Eigen::Index>::max());
    std::fill(hi.begin(), hi.end(), -1);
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
    out.positions[k] = std::move(aligned.positions);
    out.orientations[k] = std::move(aligned.orientations);
  }
  if (reference_index) *reference_index = static_cast<Eigen::Index>(ref);
  return out;
}

// ----------------------------------------------------------------------------- pipeline
Preprocessed preprocess(const std::vector<Demonstration>& demos, const PreprocessOptions& options) {
  if (demos.empty()) throw std::invalid_argument("preprocess: no demonstrations");
  if (options.samples < 2) {
    throw std::invalid_argument("preprocess: samples must be >= 2, got " +
                                std::to_string(options.samples));
  }
  check_tolerance(options.eps_position, "preprocess", "eps_position");
  check_tolerance(options.eps_angle, "preprocess", "eps_angle");
  check_tolerance(options.idle_position, "preprocess", "idle_position");
  check_tolerance(options.idle_angle, "preprocess", "idle_angle");
  if (!std::isfinite(options.angle_scale) || options.angle_scale < 0.0) {
    throw std::invalid_argument("preprocess: angle_scale must be finite and >= 0");
  }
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
  for (const auto& demo : demos) {
    const Demonstration still_removed =
        remove_idle(demo, options.idle_position, options.idle_angle);
    double eps_p = options.eps_position, eps_a = options.eps_angle;
    std::vector<Eigen::Index> keys = rdp_keypoints(still_removed, eps_p, eps_a);
    // Noisier data than the tolerances would pin nearly every sample; coarsen until at most
    // n / 2 key points remain (a zero tolerance first becomes 1e-6 so doubling can act).
    while (keys.size() > cap) {
      if (eps_p == 0.0) eps_p = 1e-6;
      if (eps_a == 0.0) eps_a = 1e-6;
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
  result.aligned = align(resampled, options.reference, options.band, &report.dtw_costs,
                         &report.reference);
  return result;
}

}  // namespace gco
