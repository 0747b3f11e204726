// Exact dynamic time warping on positions. One O(nm) pass: two rolling rows of costs (the
// full cost matrix is never stored) and a band-compact uint8 direction matrix for the path.

#include "gco/preprocessing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace gco {

namespace {

// Direction of the predecessor of a cell.
constexpr std::uint8_t kDiagonal = 0;  // (i - 1, j - 1)
constexpr std::uint8_t kUp = 1;        // (i - 1, j)
constexpr std::uint8_t kLeft = 2;      // (i, j - 1)

// 2^30 direction bytes (1 GiB) is already far beyond any demonstration; beyond it, ask for a band.
constexpr std::size_t kMaxCells = std::size_t{1} << 30;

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

}  // namespace

DtwResult dtw(const Positions& a, const Positions& b, Eigen::Index band) {
  check_sequence(a, "a");
  check_sequence(b, "b");
  const Eigen::Index n = a.rows();
  const Eigen::Index m = b.rows();
  const Eigen::Index diff = n > m ? n - m : m - n;
  // The band must contain |n - m|, otherwise the end cell (n-1, m-1) is unreachable.
  const Eigen::Index w = band < 0 ? std::max(n, m) : std::max(band, diff);
  auto lo_of = [&](Eigen::Index i) { return std::max<Eigen::Index>(0, i - w); };
  auto hi_of = [&](Eigen::Index i) { return std::min<Eigen::Index>(m - 1, i + w); };

  std::vector<std::size_t> offset(static_cast<std::size_t>(n) + 1, 0);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto width = static_cast<std::size_t>(hi_of(i) - lo_of(i) + 1);
    offset[static_cast<std::size_t>(i) + 1] = offset[static_cast<std::size_t>(i)] + width;
    if (offset[static_cast<std::size_t>(i) + 1] > kMaxCells) {
      throw std::invalid_argument("dtw: " + std::to_string(n) + " x " + std::to_string(m) +
                                  " exceeds 2^30 cells; pass a Sakoe-Chiba band");
    }
  }
  std::vector<std::uint8_t> dir(offset.back());

  // Contiguous coordinates of b (Positions is column-major: each column is contiguous).
  const double* bx = b.data();
  const double* by = bx + m;
  const double* bz = by + m;
  const double inf = std::numeric_limits<double>::infinity();
  // Row buffers shifted by one: slot j + 1 holds column j, slot 0 is the j = -1 sentinel (inf).
  std::vector<double> prev(static_cast<std::size_t>(m) + 2, inf);
  std::vector<double> cur(static_cast<std::size_t>(m) + 2, inf);
  std::vector<double> dist(static_cast<std::size_t>(m));

  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index lo = lo_of(i);
    const Eigen::Index hi = hi_of(i);
    const double ax = a(i, 0), ay = a(i, 1), az = a(i, 2);
    double* d = dist.data();
    for (Eigen::Index j = lo; j <= hi; ++j) {  // separate loop so the sqrt vectorises
      const double dx = ax - bx[j], dy = ay - by[j], dz = az - bz[j];
      d[j] = std::sqrt(dx * dx + dy * dy + dz * dz);
    }
    std::uint8_t* row_dir = dir.data() + offset[static_cast<std::size_t>(i)] - lo;
    double* c = cur.data() + 1;         // c[j] = D(i, j), c[-1] = sentinel
    const double* p = prev.data() + 1;  // p[j] = D(i - 1, j)
    c[lo - 1] = inf;                    // (i, lo - 1) lies outside the band
    if (i == 0) {
      double acc = 0.0;
      for (Eigen::Index j = lo; j <= hi; ++j) {
        acc += d[j];
        c[j] = acc;
        row_dir[j] = kLeft;
      }
      row_dir[0] = kDiagonal;  // the start; never followed
    } else {
      for (Eigen::Index j = lo; j <= hi; ++j) {
        double best = p[j - 1];
        std::uint8_t k = kDiagonal;
        if (p[j] < best) {
          best = p[j];
          k = kUp;
        }
        if (c[j - 1] < best) {
          best = c[j - 1];
          k = kLeft;
        }
        c[j] = best + d[j];
        row_dir[j] = k;
      }
    }
    // The next row may read (i, hi + 1) as its "up" neighbour: outside this row's band.
    if (hi + 1 < m) c[hi + 1] = inf;
    std::swap(prev, cur);
  }

  DtwResult result;
  result.cost = prev[static_cast<std::size_t>(m)];
  result.path.reserve(static_cast<std::size_t>(n + m));
  Eigen::Index i = n - 1, j = m - 1;
  result.path.emplace_back(i, j);
  while (i > 0 || j > 0) {
    const std::uint8_t k = dir[offset[static_cast<std::size_t>(i)] +
                               static_cast<std::size_t>(j - lo_of(i))];
    if (i == 0 || k == kLeft) {
      --j;
    } else if (j == 0 || k == kUp) {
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

}  // namespace gco
