// Exact dynamic time warping, one O(nm) pass over anti-diagonals: the cells of diagonal
// k = i + j depend only on diagonals k − 1 and k − 2, so the inner loop has no carried
// dependency and vectorises (row order chains every cell to its left neighbour: min + add
// latency per cell). Three rolling diagonals of costs (the full matrix is never stored) and a
// band-compact uint8 direction matrix, diagonal by diagonal, for the path. The arithmetic per
// cell is the textbook one (no reassociation, no FMA), so costs and paths are those of the
// row-order recurrence bit for bit.

#include "gco/preprocessing.hpp"

#include "bounds.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

// Runtime dispatch to an AVX2 build of the two kernels where the CPU has it (GCC/Clang ifunc);
// AVX2 without FMA, so both builds round identically.
#if defined(__x86_64__) && defined(__ELF__) && !defined(__SANITIZE_ADDRESS__) && \
    (defined(__clang__) ? __clang_major__ >= 14 : defined(__GNUC__))
#define GCO_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define GCO_SIMD_CLONES
#endif

namespace gco {

namespace {

// Direction byte of a cell: bit 0 set when (i − 1, j) beat (i − 1, j − 1), bit 1 when
// (i, j − 1) beat the better of those two. Predecessor: left if bit 1, else up if bit 0, else the
// diagonal (ties prefer the diagonal, then up, then left). Bits, not a 0/1/2 code: the
// comparisons then vectorise.
constexpr std::uint8_t kUpBit = 1;
constexpr std::uint8_t kLeftBit = 2;

// 2^30 direction bytes (1 GiB) is already far beyond any demonstration; beyond it, ask for a band.
// The same number bounds the band: a pair that fits has max(n, m) <= 2^30 (a path visits a
// cell on every diagonal), so a wider band would not constrain it.
constexpr std::size_t kMaxCells = static_cast<std::size_t>(kMaxDtwBand);

void check_band(Eigen::Index band) { detail::check_optional_range("dtw: band", band, kMaxDtwBand); }

void check_sequence(const Positions& p, const char* name) {
  if (p.rows() == 0) throw std::invalid_argument(std::string("dtw: ") + name + " is empty");
  if (!p.allFinite()) {
    throw std::invalid_argument(std::string("dtw: ") + name + " has a non-finite value");
  }
  // Keeps squared distances and the summed cost finite.
  if (p.cwiseAbs().maxCoeff() > 1e12) {
    throw std::invalid_argument(std::string("dtw: ") + name +
                                " has a coordinate beyond 1e12 m in magnitude");
  }
}

/// One diagonal: c[i] = d[i] + min(diag, up, left) with diag = p2[i − 1], up = p1[i − 1],
/// left = p1[i], for i in [lo, hi]; dir[i − lo] as described at kUpBit.
GCO_SIMD_CLONES
void diagonal_step(const double* __restrict d, const double* __restrict p2,
                   const double* __restrict p1, double* __restrict c, std::uint8_t* __restrict dir,
                   std::ptrdiff_t lo, std::ptrdiff_t hi) {
  const std::ptrdiff_t count = hi - lo + 1;
  d += lo;
  c += lo;
  p2 += lo - 1;
  p1 += lo - 1;
  for (std::ptrdiff_t t = 0; t < count; ++t) {
    const double dg = p2[t], up = p1[t], lf = p1[t + 1];
    const double b1 = up < dg ? up : dg;
    c[t] = (lf < b1 ? lf : b1) + d[t];
    const std::int64_t u = up < dg, l = lf < b1;
    dir[t] = static_cast<std::uint8_t>(u | (l << 1));
  }
}

/// Euclidean distances d[i] = |a_i − b_{k−i}| for i in [lo, hi]; r* point at b reversed,
/// shifted so that r[i] = b[k − i].
GCO_SIMD_CLONES
void position_costs(const double* __restrict ax, const double* __restrict ay,
                    const double* __restrict az, const double* __restrict rx,
                    const double* __restrict ry, const double* __restrict rz, double* __restrict d, std::ptrdiff_t lo, std::ptrdiff_t hi) {
  for (std::ptrdiff_t i = lo; i <= hi; ++i) {
    const double dx = ax[i] - rx[i], dy = ay[i] - ry[i], dz = az[i] - rz[i];
    d[i] = std::sqrt(dx * dx + dy * dy + dz * dz);
  }
}

/// The DP over anti-diagonals; `costs(k, lo, hi, d)` fills d[i] with the local cost of cell
/// (i, k − i) for i in [lo, hi]. With a finite `bound` (the cost of some admissible path) cells
/// are pruned as in PrunedDTW: a cell is computed only if a predecessor was computed with a cost
/// <= bound. A cell whose true cost is <= bound has all its cheapest predecessors <= bound too,
/// so by induction it is computed exactly, with the same comparisons: the optimal path (every
/// prefix <= the total <= bound) and its cost are unchanged; only cells that cannot be on it are
/// skipped or overestimated. Returns cost inf (no path) when the end was pruned.
template <class Costs>
DtwResult dtw_diagonals(Eigen::Index n, Eigen::Index m, Eigen::Index band, Costs&& costs,
                        double bound = std::numeric_limits<double>::infinity()) {
  const Eigen::Index diff = n > m ? n - m : m - n;
  // The band must contain |n - m|, otherwise the end cell (n-1, m-1) is unreachable.
  const Eigen::Index w = band < 0 ? std::max(n, m) : std::max(band, diff);
  const Eigen::Index diagonals = n + m - 1;
  // Rows of diagonal k: 0 <= i < n, 0 <= k - i < m, |2i - k| <= w.
  auto lo_of = [&](Eigen::Index k) {
    return std::max({Eigen::Index{0}, k - (m - 1), (k - w + 1) / 2 > 0 ? (k - w + 1) / 2 : 0});
  };
  auto hi_of = [&](Eigen::Index k) { return std::min({n - 1, k, (k + w) / 2}); };

  std::vector<std::size_t> offset(static_cast<std::size_t>(diagonals) + 1, 0);
  std::vector<Eigen::Index> lo(static_cast<std::size_t>(diagonals));
  for (Eigen::Index k = 0; k < diagonals; ++k) {
    const Eigen::Index l = lo_of(k), h = hi_of(k);
    lo[static_cast<std::size_t>(k)] = l;
    const auto width = static_cast<std::size_t>(h >= l ? h - l + 1 : 0);
    offset[static_cast<std::size_t>(k) + 1] = offset[static_cast<std::size_t>(k)] + width;
    if (offset[static_cast<std::size_t>(k) + 1] > kMaxCells) {
      throw std::invalid_argument("dtw: " + std::to_string(n) + " x " + std::to_string(m) +
                                  " exceeds 2^30 cells; pass a Sakoe-Chiba band");
    }
  }
  // Only the computed cells are written and only path cells read: no need to zero it.
  std::unique_ptr<std::uint8_t[]> dir(new std::uint8_t[std::max<std::size_t>(offset.back(), 1)]);

  const double inf = std::numeric_limits<double>::infinity();
  const bool prune = bound < inf;
  // Three diagonals indexed by row, shifted by one: slot i + 1 holds row i, slot 0 is i = −1.
  // valid[b]: rows of buffer b that hold this diagonal's value or inf (not a stale one).
  const auto width = static_cast<std::size_t>(n) + 2;
  std::vector<double> buf(3 * width, inf), dist(width);
  double* diag[3] = {buf.data() + 1, buf.data() + width + 1, buf.data() + 2 * width + 1};
  Eigen::Index vlo[3] = {-1, -1, -1}, vhi[3] = {n, n, n};
  auto make_valid = [&](int b, Eigen::Index from, Eigen::Index to) {  // rows [from, to] read next
    if (from > to) return;
    if (to < vlo[b] || from > vhi[b]) {
      std::fill(diag[b] + from, diag[b] + to + 1, inf);
      vlo[b] = from;
      vhi[b] = to;
      return;
    }
    if (from < vlo[b]) std::fill(diag[b] + from, diag[b] + vlo[b], inf);
    if (to > vhi[b]) std::fill(diag[b] + vhi[b] + 1, diag[b] + to + 1, inf);
    vlo[b] = std::min(vlo[b], from);
    vhi[b] = std::max(vhi[b], to);
  };
  // Rows of diagonals k − 1 and k − 2 whose cost is <= bound (empty: first > last).
  Eigen::Index live1_a = 0, live1_b = -1, live2_a = 0, live2_b = -1;
  bool end_computed = false;
  double* d = dist.data() + 1;
  for (Eigen::Index k = 0; k < diagonals; ++k) {
    const Eigen::Index l = lo[static_cast<std::size_t>(k)], h = hi_of(k);
    const int cb = static_cast<int>(k % 3), b1 = static_cast<int>((k + 2) % 3),
              b2 = static_cast<int>((k + 1) % 3);
    double* c = diag[cb];
    Eigen::Index s = l, e = h;
    if (prune && k > 0) {
      Eigen::Index from = n, to = -1;
      if (live1_a <= live1_b) from = std::min(from, live1_a), to = std::max(to, live1_b + 1);
      if (live2_a <= live2_b) from = std::min(from, live2_a + 1), to = std::max(to, live2_b + 1);
      s = std::max(s, from);
      e = std::min(e, to);
    }
    Eigen::Index live_a = 0, live_b = -1;
    if (s <= e) {
      std::uint8_t* out = dir.get() + offset[static_cast<std::size_t>(k)] + (s - l);
      costs(k, s, e, d);
      if (k == 0) {
        c[0] = d[0];
        out[0] = 0;  // the start; never followed
      } else {
        make_valid(b1, s - 1, e);
        make_valid(b2, s - 1, e - 1);
        diagonal_step(d, diag[b2], diag[b1], c, out, s, e);
      }
      // Later diagonals read this one at rows s − 1 and e + 1: not computed there.
      c[s - 1] = inf;
      c[e + 1] = inf;
      vlo[cb] = s - 1;
      vhi[cb] = e + 1;
      if (prune) {
        for (Eigen::Index i = s; i <= e; ++i)
          if (c[i] <= bound) { live_a = i; break; }
        for (Eigen::Index i = e; i >= live_a; --i)
          if (c[i] <= bound) { live_b = i; break; }
      }
      end_computed = k == diagonals - 1 && s <= n - 1 && n - 1 <= e;
    } else {
      vlo[cb] = 0;  // nothing valid
      vhi[cb] = -1;
    }
    live2_a = live1_a;
    live2_b = live1_b;
    live1_a = live_a;
    live1_b = live_b;
  }

  DtwResult result;
  if (!end_computed) {
    result.cost = inf;
    return result;
  }
  result.cost = diag[(diagonals - 1) % 3][n - 1];
  result.path.reserve(static_cast<std::size_t>(n + m));
  Eigen::Index i = n - 1, j = m - 1;
  result.path.emplace_back(i, j);
  while (i > 0 || j > 0) {
    const auto k = static_cast<std::size_t>(i + j);
    const std::uint8_t step = dir.get()[offset[k] + static_cast<std::size_t>(i - lo[k])];
    if (i == 0 || (step & kLeftBit)) {
      --j;
    } else if (j == 0 || (step & kUpBit)) {
      --i;
    } else {
      --i;
      --j;
    }
    result.path.emplace_back(i, j);
  }
  std::reverse(result.path.begin(), result.path.end());
  return result;
}

/// Exact DTW, pruned: a cheap run in a narrow band (its path is admissible, so its cost bounds
/// the optimum) gives the bound for the full run. Falls back to the unpruned run should the
/// bound ever prune the end (it cannot, up to the rounding margin).
template <class Costs>
DtwResult exact_dtw(Eigen::Index n, Eigen::Index m, Eigen::Index band, Costs&& costs) {
  const Eigen::Index diff = n > m ? n - m : m - n;
  const Eigen::Index w = band < 0 ? std::max(n, m) : std::max(band, diff);
  const Eigen::Index narrow = std::max(diff, std::max(n, m) / 20);
  if (n * m >= 4096 && 4 * narrow < w) {
    const double bound = dtw_diagonals(n, m, narrow, costs).cost;
    if (std::isfinite(bound)) {
      DtwResult r = dtw_diagonals(n, m, band, costs, bound * (1.0 + 1e-9));
      if (std::isfinite(r.cost)) return r;
    }
  }
  return dtw_diagonals(n, m, band, costs);
}

/// Column i of p, b reversed: rev(p)[t] = p[m − 1 − t], so b[k − i] = rev[m − 1 − k + i].
std::vector<double> reversed_columns(const Positions& p) {
  const Eigen::Index m = p.rows();
  std::vector<double> r(static_cast<std::size_t>(3 * m));
  for (int c = 0; c < 3; ++c)
    for (Eigen::Index t = 0; t < m; ++t) r[static_cast<std::size_t>(c * m + t)] = p(m - 1 - t, c);
  return r;
}

}  // namespace

DtwResult dtw(const Positions& a, const Positions& b, Eigen::Index band) {
  check_band(band);
  check_sequence(a, "a");
  check_sequence(b, "b");
  const Eigen::Index n = a.rows(), m = b.rows();
  const double* ax = a.data();  // column-major: each coordinate contiguous
  const std::vector<double> rb = reversed_columns(b);
  return exact_dtw(n, m, band, [&](Eigen::Index k, Eigen::Index lo, Eigen::Index hi, double* d) {
    const std::ptrdiff_t shift = m - 1 - k;  // r[i] = rev[shift + i] = b[k − i]
    position_costs(ax, ax + n, ax + 2 * n, rb.data() + shift, rb.data() + m + shift,
                   rb.data() + 2 * m + shift, d, lo, hi);
  });
}

DtwResult dtw(const Positions& a, const Quaternions& qa, const Positions& b,
              const Quaternions& qb, double angle_scale, Eigen::Index band) {
  check_band(band);
  check_sequence(a, "a");
  check_sequence(b, "b");
  if (qa.rows() != a.rows() || qb.rows() != b.rows()) {
    throw std::invalid_argument("dtw: each sequence needs one quaternion per position");
  }
  if (!std::isfinite(angle_scale) || angle_scale < 0.0) {
    throw std::invalid_argument("dtw: angle_scale must be finite and >= 0, got " +
                                std::to_string(angle_scale));
  }
  // Unit rows once (rotation_angle assumes unit quaternions).
  auto unit = [](const Quaternions& q, const char* name) {
    Quaternions u(q.rows(), 4);
    for (Eigen::Index i = 0; i < q.rows(); ++i) {
      const double norm = q.row(i).norm();
      if (!std::isfinite(norm) || norm < 1e-12) {
        throw std::invalid_argument(std::string("dtw: quaternion ") + std::to_string(i) + " of " +
                                    name + " is zero or not finite");
      }
      u.row(i) = q.row(i) / norm;
    }
    return u;
  };
  const Quaternions ua = unit(qa, "a"), ub = unit(qb, "b");
  const Eigen::Index n = a.rows(), m = b.rows();
  const double* ax = a.data();
  const std::vector<double> rb = reversed_columns(b);
  return exact_dtw(n, m, band, [&](Eigen::Index k, Eigen::Index lo, Eigen::Index hi, double* d) {
    const std::ptrdiff_t shift = m - 1 - k;
    position_costs(ax, ax + n, ax + 2 * n, rb.data() + shift, rb.data() + m + shift,
                   rb.data() + 2 * m + shift, d, lo, hi);
    for (Eigen::Index i = lo; i <= hi; ++i) {
      d[i] += angle_scale * rotation_angle(quaternion_at(ua, i), quaternion_at(ub, k - i));
    }
  });
}

}  // namespace gco
