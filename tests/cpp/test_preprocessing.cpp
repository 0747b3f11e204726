// Preprocessing tested against independent truth: a recursive brute-force RDP with its own
// slerp and angle formulas, a textbook full-matrix DTW, analytic warps and analytic curves.
#include <gco/preprocessing.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include "expect_invalid.hpp"

namespace {

using gco::Demonstration;
using gco::Positions;
using gco::Quaternions;
using Eigen::Index;

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::Quaterniond q_at(const Demonstration& d, Index i) {
  return gco::quaternion_at(d.orientations, i).normalized();
}

// Angle between rotations via Eigen's AngleAxis (not the atan2 formula of the library).
double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const double t = Eigen::AngleAxisd(a.inverse() * b).angle();  // in [0, 2 pi)
  return std::min(t, 2.0 * kPi - t);
}

// Slerp through the exponential map: a * exp(s * log(a^-1 b)), shortest path.
Eigen::Quaterniond slerp_ref(const Eigen::Quaterniond& a, Eigen::Quaterniond b, double s) {
  if (a.dot(b) < 0.0) b.coeffs() = -b.coeffs();
  const Eigen::AngleAxisd rel(a.inverse() * b);
  return a * Eigen::Quaterniond(Eigen::AngleAxisd(s * rel.angle(), rel.axis()));
}

// A random walk in pose space: n samples, steps up to `step` metres and `turn` radians.
Demonstration random_walk(Index n, std::uint64_t seed, double step = 0.01, double turn = 0.05) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Demonstration d;
  d.time.resize(n);
  d.positions.resize(n, 3);
  d.orientations.resize(n, 4);
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  double t = 0.0;
  for (Index i = 0; i < n; ++i) {
    d.time(i) = t;
    d.positions.row(i) = p.transpose();
    gco::set_quaternion(d.orientations, i, q);
    t += 0.01 + 0.01 * (u(rng) + 1.0);
    p += step * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    q = (q * Eigen::Quaterniond(Eigen::AngleAxisd(turn * u(rng), axis))).normalized();
  }
  return d;
}

// ------------------------------------------------------------------ brute-force RDP reference
struct Departure {
  double position, angle;
};

Departure departure_ref(const Demonstration& d, Index lo, Index hi, Index k, double eps_p) {
  const Eigen::Vector3d a = d.positions.row(lo), b = d.positions.row(hi), p = d.positions.row(k);
  const double len = (b - a).norm();
  double u = 0.0;
  if (len > 0.0) u = std::min(1.0, std::max(0.0, (p - a).dot(b - a) / (len * len)));
  const double dp = (p - (a + u * (b - a))).norm();
  const double s = (len > eps_p && len > 0.0) ? u : (d.time(k) - d.time(lo)) / (d.time(hi) - d.time(lo));
  const double da = angle_between(q_at(d, k), slerp_ref(q_at(d, lo), q_at(d, hi), s));
  return {dp, da};
}

double norm_ratio(double x, double eps) { return eps > 0 ? x / eps : (x > 0 ? kInf : 0.0); }

void rdp_ref(const Demonstration& d, Index lo, Index hi, double ep, double ea, std::set<Index>& keep) {
  keep.insert(lo);
  keep.insert(hi);
  double best = -1;
  Index arg = -1;
  for (Index k = lo + 1; k < hi; ++k) {
    const auto dep = departure_ref(d, lo, hi, k, ep);
    const double s = std::max(norm_ratio(dep.position, ep), norm_ratio(dep.angle, ea));
    if (s > best) {
      best = s;
      arg = k;
    }
  }
  if (best > 1.0) {
    rdp_ref(d, lo, arg, ep, ea, keep);
    rdp_ref(d, arg, hi, ep, ea, keep);
  }
}

TEST(Rdp, MatchesBruteForceReferenceOnRandomPolylines) {
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const Index n = 50 + static_cast<Index>(seed * 37 % 400);
    const auto d = random_walk(n, seed);
    const double ep = 0.004 * static_cast<double>(seed % 4 + 1);
    const double ea = 0.03 * static_cast<double>(seed % 3 + 1);
    std::set<Index> ref;
    rdp_ref(d, 0, n - 1, ep, ea, ref);
    const auto got = gco::rdp_keypoints(d, ep, ea);
    EXPECT_EQ(std::vector<Index>(ref.begin(), ref.end()), got) << "seed " << seed;
    EXPECT_LT(got.size(), static_cast<std::size_t>(n)) << "tolerances should drop something";
  }
}

TEST(Rdp, EveryDroppedSampleIsWithinToleranceOfItsChord) {
  for (std::uint64_t seed = 20; seed < 26; ++seed) {
    const auto d = random_walk(300, seed);
    const double ep = 0.01, ea = 0.05;
    const auto keys = gco::rdp_keypoints(d, ep, ea);
    ASSERT_EQ(keys.front(), 0);
    ASSERT_EQ(keys.back(), 299);
    for (std::size_t s = 0; s + 1 < keys.size(); ++s) {
      for (Index k = keys[s] + 1; k < keys[s + 1]; ++k) {
        const auto dep = departure_ref(d, keys[s], keys[s + 1], k, ep);
        EXPECT_LE(dep.position, ep * (1 + 1e-9)) << "seed " << seed << " sample " << k;
        EXPECT_LE(dep.angle, ea * (1 + 1e-9)) << "seed " << seed << " sample " << k;
      }
    }
  }
}

// Moves 0.5 m along x, tilts 90 degrees about y in place, moves another 0.5 m.
Demonstration move_tilt_move(Index per_phase = 100) {
  const Index n = 3 * per_phase;
  Demonstration d;
  d.time = Eigen::VectorXd::LinSpaced(n, 0.0, 3.0);
  d.positions = Positions::Zero(n, 3);
  d.orientations.resize(n, 4);
  for (Index i = 0; i < n; ++i) {
    const double f = static_cast<double>(i % per_phase) / static_cast<double>(per_phase - 1);
    const Index phase = i / per_phase;
    d.positions(i, 0) = phase == 0 ? 0.5 * f : (phase == 1 ? 0.5 : 0.5 + 0.5 * f);
    const double angle = phase == 0 ? 0.0 : (phase == 1 ? 0.5 * kPi * f : 0.5 * kPi);
    gco::set_quaternion(d.orientations, i,
                        Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY())));
  }
  return d;
}

TEST(Rdp, InPlaceRotationSurvivesSimplification) {
  const auto d = move_tilt_move();
  const auto keys = gco::rdp_keypoints(d, 1e-3, 0.01);
  // The tilt starts at sample 100 (position 0.5, 0 rad) and ends at 199 (position 0.5, pi/2).
  const std::set<Index> k(keys.begin(), keys.end());
  EXPECT_TRUE(k.count(99) || k.count(100)) << "start of the tilt lost";
  EXPECT_TRUE(k.count(199) || k.count(200)) << "end of the tilt lost";
  // Position-only RDP (an angle tolerance above pi, the largest rotation angle) sees one
  // straight line and keeps only the ends: the failure we avoid.
  EXPECT_EQ(gco::rdp_keypoints(d, 1e-3, 4.0), (std::vector<Index>{0, 299}));
}

// ------------------------------------------------------------------ DTW reference (textbook)
gco::DtwResult dtw_ref(const Positions& a, const Positions& b, Index band) {
  const Index n = a.rows(), m = b.rows();
  const Index w = band < 0 ? std::max(n, m) : std::max(band, std::abs(n - m));
  Eigen::MatrixXd D = Eigen::MatrixXd::Constant(n + 1, m + 1, kInf);
  D(0, 0) = 0.0;
  for (Index i = 1; i <= n; ++i) {
    for (Index j = 1; j <= m; ++j) {
      if (std::abs(i - j) > w) continue;
      const double c = (a.row(i - 1) - b.row(j - 1)).norm();
      D(i, j) = c + std::min({D(i - 1, j - 1), D(i - 1, j), D(i, j - 1)});
    }
  }
  gco::DtwResult r;
  r.cost = D(n, m);
  Index i = n, j = m;
  while (i >= 1 && j >= 1) {
    r.path.emplace_back(i - 1, j - 1);
    if (i == 1 && j == 1) break;
    const double dg = D(i - 1, j - 1), up = D(i - 1, j), lf = D(i, j - 1);
    // Same tie rule as documented: diagonal, then up, then left.
    if (dg <= up && dg <= lf) {
      --i;
      --j;
    } else if (up <= lf) {
      --i;
    } else {
      --j;
    }
  }
  std::reverse(r.path.begin(), r.path.end());
  return r;
}

Positions random_positions(Index n, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Positions p(n, 3);
  for (Index i = 0; i < n; ++i) p.row(i) << g(rng), g(rng), g(rng);
  return p;
}

TEST(Dtw, MatchesFullMatrixReferenceWithAndWithoutBand) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<Index> size(1, 70);
  for (int trial = 0; trial < 60; ++trial) {
    const Index n = size(rng), m = size(rng);
    const Positions a = random_positions(n, rng), b = random_positions(m, rng);
    for (const Index band : {Index{-1}, Index{0}, Index{3}, Index{10}}) {
      const auto got = gco::dtw(a, b, band);
      const auto ref = dtw_ref(a, b, band);
      ASSERT_NEAR(got.cost, ref.cost, 1e-9 * (1 + ref.cost)) << n << "x" << m << " band " << band;
      EXPECT_EQ(got.path, ref.path) << n << "x" << m << " band " << band;
      // The path's own cost is the reported cost.
      double along = 0;
      for (const auto& [i, j] : got.path) along += (a.row(i) - b.row(j)).norm();
      EXPECT_NEAR(along, got.cost, 1e-9 * (1 + along));
    }
  }
}

TEST(Dtw, BandNeverBeatsUnconstrainedAndWideBandEqualsIt) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 10; ++trial) {
    const Positions a = random_positions(80, rng), b = random_positions(95, rng);
    const double free = gco::dtw(a, b).cost;
    EXPECT_GE(gco::dtw(a, b, 2).cost, free - 1e-12);
    EXPECT_NEAR(gco::dtw(a, b, 200).cost, free, 1e-12);
  }
}

TEST(Dtw, IdenticalSequencesCostZeroOnTheDiagonal) {
  std::mt19937_64 rng(3);
  const Positions a = random_positions(40, rng);
  const auto r = gco::dtw(a, a);
  EXPECT_EQ(r.cost, 0.0);
  ASSERT_EQ(r.path.size(), 40u);
  for (Index i = 0; i < 40; ++i) EXPECT_EQ(r.path[static_cast<std::size_t>(i)], std::make_pair(i, i));
}

Eigen::RowVector3d helix(double u) {  // u in [0, 1]; no self-overlap, nearly constant speed
  return {0.3 * std::cos(4.0 * u), 0.3 * std::sin(4.0 * u), 0.5 * u};
}

TEST(Dtw, ShiftedAndStretchedSignalAlignsBackWithinOneSample) {
  const Index n = 400;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> shift_d(10, 60), stretch_d(0.6, 1.6);
    const double shift = shift_d(rng), stretch = stretch_d(rng);
    const Index m = static_cast<Index>(std::lround(static_cast<double>(n) * stretch)) + 80;
    Positions a(n, 3), b(m, 3);
    for (Index j = 0; j < n; ++j) a.row(j) = helix(static_cast<double>(j) / (n - 1));
    // b(k) = a delayed by `shift` samples, played at 1/stretch the speed, held at both ends.
    auto phase_of_b = [&](Index k) {  // reference index (fractional) that b(k) shows
      return std::clamp((static_cast<double>(k) - shift) / stretch, 0.0, static_cast<double>(n - 1));
    };
    for (Index k = 0; k < m; ++k) b.row(k) = helix(phase_of_b(k) / (n - 1));
    const auto r = gco::dtw(a, b);
    for (const auto& [j, k] : r.path) {
      EXPECT_LE(std::abs(phase_of_b(k) - static_cast<double>(j)), 1.0)
          << "seed " << seed << " ref " << j << " demo " << k;
    }
  }
}

TEST(Align, WarpedCopyAlignsOntoTheReferenceWithinOneSample) {
  const Index n = 300;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> shift_d(5, 40), stretch_d(0.7, 0.95);
    const double shift = shift_d(rng), stretch = stretch_d(rng);
    std::vector<Demonstration> demos(2);
    for (auto& d : demos) {
      d.time = Eigen::VectorXd::LinSpaced(n, 0, 1);
      d.positions.resize(n, 3);
      d.orientations.resize(n, 4);
    }
    for (Index j = 0; j < n; ++j) {
      const double u_ref = static_cast<double>(j) / (n - 1);
      const double u_b = std::clamp((static_cast<double>(j) - shift) / stretch, 0.0, n - 1.0) / (n - 1);
      demos[0].positions.row(j) = helix(u_ref);
      demos[1].positions.row(j) = helix(u_b);
      // Orientation encodes the phase, so following the index map is checkable.
      gco::set_quaternion(demos[0].orientations, j, Eigen::Quaterniond(Eigen::AngleAxisd(u_ref, Eigen::Vector3d::UnitZ())));
      gco::set_quaternion(demos[1].orientations, j, Eigen::Quaterniond(Eigen::AngleAxisd(u_b, Eigen::Vector3d::UnitZ())));
    }
    std::vector<double> costs;
    Index ref = -1;
    const auto set = gco::align(demos, gco::AlignmentReference::First, -1, &costs, &ref);
    ASSERT_EQ(ref, 0);
    ASSERT_EQ(set.demonstrations(), 2u);
    ASSERT_EQ(set.samples(), n);
    EXPECT_TRUE(set.positions[0].isApprox(demos[0].positions));
    const double spacing = (helix(1.0 / (n - 1)) - helix(0.0)).norm();
    // b covers the reference only up to phase (n - 1 - shift) / stretch ... which exceeds n - 1
    // for stretch < 1 minus the shift; check every index b actually shows.
    const double last_shown = (static_cast<double>(n - 1) - shift) / stretch;
    for (Index j = 0; j < n && j <= last_shown; ++j) {
      EXPECT_LE((set.positions[1].row(j) - demos[0].positions.row(j)).norm(), 1.0001 * spacing)
          << "seed " << seed << " index " << j;
      const double angle = angle_between(gco::quaternion_at(set.orientations[1], j),
                                         q_at(demos[0], j));
      EXPECT_LE(angle, 1.0001 / (n - 1)) << "orientation does not follow the index map, j=" << j;
    }
    EXPECT_GT(costs[1], 0.0);
    EXPECT_EQ(costs[0], 0.0);
  }
}

// ------------------------------------------------------------------ resampling
TEST(Resample, KeepsEndsAndKeyPointsWithUniformSpacing) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    // A smooth, densely sampled pose curve with random speed: chord ≈ arc between outputs.
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> speed(0.2, 2.0);
    const Index raw = 3000, n = 300;
    const double scale = 0.1;
    Demonstration d;
    d.time.resize(raw);
    d.positions.resize(raw, 3);
    d.orientations.resize(raw, 4);
    double u = 0.0;
    for (Index i = 0; i < raw; ++i) {
      d.time(i) = static_cast<double>(i) * 0.01;
      d.positions.row(i) = helix(u);
      gco::set_quaternion(d.orientations, i, Eigen::Quaterniond(Eigen::AngleAxisd(1.5 * u, Eigen::Vector3d::UnitX())));
      u += speed(rng) / static_cast<double>(raw);
    }
    const std::vector<Index> keys{0, 400, 401, 1700, 2500, raw - 1};
    const auto out = gco::resample(d, n, keys, scale);
    ASSERT_EQ(out.size(), n);
    EXPECT_NO_THROW(out.validate());
    EXPECT_EQ(out.positions.row(0), d.positions.row(0));
    EXPECT_EQ(out.positions.row(n - 1), d.positions.row(raw - 1));
    // Each key point appears as an output sample, in order.
    Index from = 0;
    for (const Index k : keys) {
      Index found = -1;
      for (Index j = from; j < n; ++j) {
        if ((out.positions.row(j) - d.positions.row(k)).norm() < 1e-12 &&
            angle_between(q_at(out, j), q_at(d, k)) < 1e-9) {
          found = j;
          break;
        }
      }
      ASSERT_GE(found, 0) << "key point " << k << " missing, seed " << seed;
      from = found + 1;
    }
    // Spacing in pose space (metres + scale * radians) against the raw curve's length.
    double length = 0.0;
    for (Index i = 1; i < raw; ++i) {
      length += (d.positions.row(i) - d.positions.row(i - 1)).norm() +
                scale * angle_between(q_at(d, i), q_at(d, i - 1));
    }
    const double h = length / static_cast<double>(n - 1);
    std::vector<double> gaps;
    for (Index j = 1; j < n; ++j) {
      gaps.push_back((out.positions.row(j) - out.positions.row(j - 1)).norm() +
                     scale * angle_between(q_at(out, j), q_at(out, j - 1)));
    }
    // Keys 400/401 form a segment shorter than h: one short gap allowed there.
    const auto k = static_cast<double>(keys.size());
    int near = 0;
    for (const double g : gaps) {
      EXPECT_LE(g, h * (n - 1) / (n - k) * 1.001) << "seed " << seed;
      if (std::abs(g - h) < 0.02 * h) ++near;
    }
    EXPECT_GE(near, static_cast<int>(gaps.size()) - 6) << "seed " << seed;
  }
}

TEST(Resample, WithoutKeyPointsStraightLineIsExactlyUniform) {
  const Index raw = 500, n = 97;
  Demonstration d;
  d.time = Eigen::VectorXd::LinSpaced(raw, 0, 1);
  d.positions = Positions::Zero(raw, 3);
  d.orientations = Quaternions::Zero(raw, 4);
  d.orientations.col(3).setOnes();
  for (Index i = 0; i < raw; ++i) d.positions(i, 0) = std::pow(d.time(i), 3);  // uneven speed
  const auto out = gco::resample(d, n);
  for (Index j = 0; j < n; ++j) {
    EXPECT_NEAR(out.positions(j, 0), static_cast<double>(j) / (n - 1), 1e-12);
  }
}

TEST(Resample, PureRotationIsNotCollapsed) {
  const auto d = move_tilt_move();
  const Index n = 1000;
  const double scale = 0.1;
  const auto out = gco::resample(d, n, gco::rdp_keypoints(d, 1e-3, 0.01), scale);
  int at_tilt = 0;
  for (Index j = 0; j < n; ++j) {
    if (std::abs(out.positions(j, 0) - 0.5) < 1e-12) ++at_tilt;
  }
  // Arc length: 1 m of translation + 0.1 * pi / 2 of rotation.
  const double expected = n * (scale * kPi / 2) / (1.0 + scale * kPi / 2);
  EXPECT_NEAR(at_tilt, expected, 3.0);
  // With orientation not counted the tilt shrinks to its two key points.
  const auto flat = gco::resample(d, n, gco::rdp_keypoints(d, 1e-3, 0.01), 0.0);
  int flat_tilt = 0;
  for (Index j = 0; j < n; ++j) flat_tilt += std::abs(flat.positions(j, 0) - 0.5) < 1e-12;
  EXPECT_LE(flat_tilt, 4);
}

TEST(Preprocess, PureInPlaceRotationSpreadsSamplesEvenlyInAngle) {
  // The position never moves; the tool turns 0 -> 2 rad about z, accelerating (angle = 2 u^2).
  const Index raw = 400, n = 101;
  Demonstration d;
  d.time = Eigen::VectorXd::LinSpaced(raw, 0, 4);
  d.positions = Positions::Constant(raw, 3, 0.3);
  d.orientations.resize(raw, 4);
  for (Index i = 0; i < raw; ++i) {
    const double u = static_cast<double>(i) / (raw - 1);
    gco::set_quaternion(d.orientations, i, Eigen::Quaterniond(Eigen::AngleAxisd(2 * u * u, Eigen::Vector3d::UnitZ())));
  }
  gco::PreprocessOptions opt;
  opt.samples = n;
  opt.smooth = false;  // the resampling alone, exactly
  const auto r = gco::preprocess({d, d, d}, opt);
  EXPECT_GT(r.report.keypoints[0], 2);  // the accelerating turn departs from a time-slerp
  const auto& q = r.aligned.orientations[0];
  // Spread over the whole turn, monotone, and evenly: no gap longer than the ideal spacing
  // h = 2 / (n - 1) inflated by the intervals the K pinned key points take, (n - 1) / (n - K).
  const double h = 2.0 / (n - 1);
  const auto k = static_cast<double>(r.report.keypoints[0]);
  EXPECT_NEAR(angle_between(gco::quaternion_at(q, 0), Eigen::Quaterniond::Identity()), 0.0, 1e-12);
  EXPECT_NEAR(angle_between(gco::quaternion_at(q, n - 1), Eigen::Quaterniond::Identity()), 2.0, 1e-12);
  int near = 0;
  for (Index j = 1; j < n; ++j) {
    const double gap = angle_between(gco::quaternion_at(q, j), gco::quaternion_at(q, j - 1));
    EXPECT_GT(gap, 0.0) << j;
    EXPECT_LE(gap, h * (n - 1) / (n - k) * 1.001) << j;
    near += std::abs(gap - h) < 0.25 * h;
  }
  EXPECT_GE(near, (n - 1) * 3 / 4);
}

TEST(Resample, RejectsBadArguments) {
  const auto d = random_walk(20, 1);
  EXPECT_THROW(gco::resample(d, 1), std::invalid_argument);
  EXPECT_THROW(gco::resample(d, 10, {20}), std::invalid_argument);
  EXPECT_THROW(gco::resample(d, 10, {-1}), std::invalid_argument);
  EXPECT_THROW(gco::resample(d, 3, {4, 5, 6}), std::invalid_argument);  // more keys than samples
  EXPECT_THROW(gco::resample(d, 10, {}, -0.1), std::invalid_argument);
}

TEST(Resample, StillDemonstrationGivesCopies) {
  Demonstration d;
  d.time = Eigen::VectorXd::LinSpaced(5, 0, 1);
  d.positions = Positions::Constant(5, 3, 0.25);
  d.orientations = Quaternions::Zero(5, 4);
  d.orientations.col(3).setOnes();
  const auto out = gco::resample(d, 50);
  ASSERT_EQ(out.size(), 50);
  EXPECT_TRUE(out.positions.allFinite());
  EXPECT_NO_THROW(out.validate());  // time still increases
  EXPECT_NEAR((out.positions.rowwise() - d.positions.row(0)).norm(), 0.0, 1e-15);
}

// ------------------------------------------------------------------ idle runs
TEST(RemoveIdle, DropsOnlyRunsWhereNothingChanges) {
  auto d = move_tilt_move(50);  // 150 samples
  // Insert idle: samples 20..29 repeat sample 20 exactly (time still increases).
  for (Index i = 21; i < 30; ++i) {
    d.positions.row(i) = d.positions.row(20);
    d.orientations.row(i) = d.orientations.row(20);
  }
  const auto out = gco::remove_idle(d, 1e-5, 1e-5);
  // 9 repeats, plus the two phase joins (49/50 and 99/100) that repeat a pose by construction.
  EXPECT_EQ(out.size(), 150 - 9 - 2);
  // The in-place tilt (position constant, orientation changing) is untouched.
  int tilt = 0;
  for (Index i = 0; i < out.size(); ++i) tilt += std::abs(out.positions(i, 0) - 0.5) < 1e-12;
  EXPECT_GE(tilt, 50);
  EXPECT_EQ(out.time(0), d.time(0));
  EXPECT_EQ(out.time(out.size() - 1), d.time(149));
}

TEST(RemoveIdle, FullyIdleDemoKeepsTwoSamples) {
  Demonstration d;
  d.time = Eigen::VectorXd::LinSpaced(10, 0, 1);
  d.positions = Positions::Zero(10, 3);
  d.orientations = Quaternions::Zero(10, 4);
  d.orientations.col(3).setOnes();
  const auto out = gco::remove_idle(d, 1e-5, 1e-5);
  EXPECT_EQ(out.size(), 2);
  EXPECT_NO_THROW(out.validate());
}

// ------------------------------------------------------------------ whole pipeline
// Demo i: the helix at its own speed profile, an idle start, a tilt in place, noise.
std::vector<Demonstration> noisy_demos(std::size_t m, std::uint64_t seed, double noise = 2e-4) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, noise);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Demonstration> demos;
  for (std::size_t k = 0; k < m; ++k) {
    const Index idle = 50 + static_cast<Index>(100 * u(rng));
    const Index moving = 2000 + static_cast<Index>(1000 * u(rng));
    const Index n = idle + moving;
    const double bend = 0.5 + u(rng);  // speed profile exponent ~ [0.5, 1.5]
    Demonstration d;
    d.time = Eigen::VectorXd::LinSpaced(n, 0, static_cast<double>(n) / 100);
    d.positions.resize(n, 3);
    d.orientations.resize(n, 4);
    for (Index i = 0; i < n; ++i) {
      const double s = i < idle ? 0.0 : std::pow(static_cast<double>(i - idle) / (moving - 1), bend);
      // Tilt while the position holds for the middle tenth of the motion.
      const double pos_u = s < 0.45 ? s / 0.9 : (s < 0.55 ? 0.5 : (s - 0.1) / 0.9);
      const double tilt = std::clamp((s - 0.45) / 0.1, 0.0, 1.0) * 0.6;
      Eigen::RowVector3d p = helix(pos_u);
      if (i >= idle) p += Eigen::RowVector3d(g(rng), g(rng), g(rng));
      d.positions.row(i) = p;
      gco::set_quaternion(d.orientations, i, Eigen::Quaterniond(Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY())));
    }
    demos.push_back(d);
  }
  return demos;
}

TEST(Preprocess, FourNoisyDemosGiveAlignedMByN) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const auto demos = noisy_demos(4, seed);
    gco::PreprocessOptions opt;
    opt.samples = 500;
    opt.smooth = false;  // the paper's steps: the idle start must stay exactly idle
    const auto r = gco::preprocess(demos, opt);
    ASSERT_EQ(r.aligned.demonstrations(), 4u);
    ASSERT_EQ(r.aligned.samples(), 500);
    ASSERT_EQ(r.report.keypoints.size(), 4u);
    ASSERT_EQ(r.report.dtw_costs.size(), 4u);
    EXPECT_EQ(r.report.dtw_costs[static_cast<std::size_t>(r.report.reference)], 0.0);
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_EQ(r.report.raw_samples[k], demos[k].size());
      EXPECT_GE(r.report.idle_removed[k], 49);  // the idle start (first sample kept)
      EXPECT_LE(r.report.keypoints[k], 250);
      ASSERT_EQ(r.aligned.positions[k].rows(), 500);
      ASSERT_EQ(r.aligned.orientations[k].rows(), 500);
      EXPECT_TRUE(r.aligned.positions[k].allFinite());
      for (Index j = 0; j < 500; ++j) {
        EXPECT_NEAR(r.aligned.orientations[k].row(j).norm(), 1.0, 1e-9);
      }
    }
    // Aligned: at every index all demos show nearly the same point (noise + one sample), while
    // plain index-wise resampling of the differently-timed demos is far apart.
    double worst = 0.0;
    for (Index j = 0; j < 500; ++j) {
      for (std::size_t k = 1; k < 4; ++k) {
        worst = std::max(worst, (r.aligned.positions[k].row(j) - r.aligned.positions[0].row(j)).norm());
      }
    }
    EXPECT_LT(worst, 0.02) << "seed " << seed;
    double unaligned = 0.0;
    const auto a = gco::resample(demos[0], 500), b = gco::resample(demos[1], 500);
    for (Index j = 0; j < 500; ++j) unaligned = std::max(unaligned, (a.positions.row(j) - b.positions.row(j)).norm());
    EXPECT_GT(unaligned, worst);
  }
}

TEST(Preprocess, MedoidAvoidsTheOutlierAndFirstIsZero) {
  auto demos = noisy_demos(4, 9);
  demos[0].positions.col(2).array() += 0.3;  // demo 0 far from the rest
  gco::PreprocessOptions opt;
  opt.samples = 200;
  opt.reject_outliers = false;  // the reference choice alone (rejection would drop demo 0)
  opt.max_disagreement = 0;
  EXPECT_NE(gco::preprocess(demos, opt).report.reference, 0);
  opt.reference = gco::AlignmentReference::First;
  EXPECT_EQ(gco::preprocess(demos, opt).report.reference, 0);
}

TEST(Preprocess, IdenticalDemosAreFine) {
  const auto one = noisy_demos(1, 4).front();
  const std::vector<Demonstration> demos(3, one);
  gco::PreprocessOptions opt;
  opt.samples = 300;
  const auto r = gco::preprocess(demos, opt);
  for (std::size_t k = 1; k < 3; ++k) {
    EXPECT_EQ(r.report.dtw_costs[k], 0.0);
    EXPECT_TRUE(r.aligned.positions[k].isApprox(r.aligned.positions[0]));
  }
}

TEST(Preprocess, NoisierThanToleranceCoarsensKeyPoints) {
  const auto demos = noisy_demos(2, 5, 5e-3);  // 5 mm noise vs 1 mm tolerance
  gco::PreprocessOptions opt;
  opt.samples = 400;
  opt.smooth = false;  // raw noise reaches RDP
  const auto r = gco::preprocess(demos, opt);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_LE(r.report.keypoints[k], 200);
    EXPECT_GT(r.report.eps_position_used[k], opt.eps_position);
  }
}

TEST(Preprocess, BadInputErrors) {
  EXPECT_THROW(gco::preprocess({}), std::invalid_argument);
  auto demos = noisy_demos(2, 1);
  gco::PreprocessOptions opt;
  opt.samples = 1;
  EXPECT_THROW(gco::preprocess(demos, opt), std::invalid_argument);
  opt = {};
  opt.eps_position = -1;
  EXPECT_THROW(gco::preprocess(demos, opt), std::invalid_argument);
  opt = {};
  opt.eps_angle = std::nan("");
  EXPECT_THROW(gco::preprocess(demos, opt), std::invalid_argument);
  demos[1].positions(3, 0) = std::nan("");
  try {
    gco::preprocess(demos);
    FAIL() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("demonstration 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(gco::rdp_keypoints(demos[0], -1e-3, 0.01), std::invalid_argument);
  EXPECT_THROW(gco::remove_idle(demos[0], 1e-5, -1), std::invalid_argument);
}

TEST(Align, RejectsMismatchedLengthsAndEmpty) {
  EXPECT_THROW(gco::align({}, gco::AlignmentReference::Medoid, -1), std::invalid_argument);
  const std::vector<Demonstration> demos{random_walk(10, 1), random_walk(11, 2)};
  EXPECT_THROW(gco::align(demos, gco::AlignmentReference::Medoid, -1), std::invalid_argument);
}

TEST(Dtw, RejectsEmptyAndNonFinite) {
  std::mt19937_64 rng(1);
  const Positions a = random_positions(5, rng);
  EXPECT_THROW(gco::dtw(a, Positions(0, 3)), std::invalid_argument);
  Positions bad = a;
  bad(2, 2) = kInf;
  EXPECT_THROW(gco::dtw(a, bad), std::invalid_argument);
}

// ---------------------------------------------------------------- bounded sizes (issue 26)

TEST(Resample, NOutsideItsBoundNamesTheRange) {
  const auto d = random_walk(20, 1);
  for (const Index n : {Index{1}, gco::kMaxResampleSamples + 1, std::numeric_limits<Index>::max()}) {
    gco::test::expect_invalid([&] { gco::resample(d, n); },
                              {"resample: n", "[2, 1000000]", "got " + std::to_string(n)});
  }
}

TEST(Dtw, ABandBeyondTheBoundIsAnInvalidArgumentAndTheBoundIsNoBand) {
  // A band near 2^63 overflowed the band arithmetic: the cost came back inf.
  std::mt19937_64 rng(3);
  const Positions a = random_positions(7, rng), b = random_positions(9, rng);
  Quaternions qa = Quaternions::Zero(7, 4), qb = Quaternions::Zero(9, 4);
  qa.col(3).setOnes();
  qb.col(3).setOnes();
  for (const Index band : {gco::kMaxDtwBand + 1, Index{1} << 62, std::numeric_limits<Index>::max()}) {
    gco::test::expect_invalid([&] { gco::dtw(a, b, band); },
                              {"dtw: band", "< 0 (none) or in [0, 1073741824]", std::to_string(band)});
    gco::test::expect_invalid([&] { gco::dtw(a, qa, b, qb, 0.1, band); }, {"dtw: band"});
    gco::test::expect_invalid(
        [&] { gco::align({random_walk(6, 1), random_walk(6, 2)}, gco::AlignmentReference::First, band); },
        {"align: band"});
  }
  const auto none = gco::dtw(a, b, -1);
  for (const Index band : {gco::kMaxDtwBand, std::numeric_limits<Index>::min()}) {
    const auto r = gco::dtw(a, b, band);
    EXPECT_EQ(r.cost, none.cost);
    EXPECT_EQ(r.path, none.path);
    EXPECT_EQ(gco::dtw(a, qa, b, qb, 0.1, band).cost, none.cost);  // identity orientations
  }
  EXPECT_EQ(none.cost, dtw_ref(a, b, -1).cost);
}

TEST(Preprocess, MoreDemonstrationsThanTheBoundAreAnInvalidArgument) {
  // Every pair is aligned and kept (m² DTW paths): 201 demonstrations are refused up front.
  const std::vector<Demonstration> many(gco::kMaxDemonstrations + 1, random_walk(12, 4));
  gco::PreprocessOptions o;
  o.samples = 8;
  gco::test::expect_invalid([&] { gco::preprocess(many, o); },
                            {"preprocess: demonstrations", "[1, 200]", "got 201"});
  std::vector<Demonstration> resampled(gco::kMaxDemonstrations + 1, gco::resample(random_walk(12, 4), 8));
  gco::test::expect_invalid([&] { gco::align(resampled, gco::AlignmentReference::First, -1); },
                            {"align: demonstrations", "[1, 200]", "got 201"});
  // At the bound: identical demos align onto themselves.
  resampled.pop_back();
  const gco::AlignedSet set = gco::align(resampled, gco::AlignmentReference::First, -1);
  ASSERT_EQ(set.demonstrations(), gco::kMaxDemonstrations);
  for (const auto& p : set.positions) EXPECT_TRUE(p.isApprox(resampled.front().positions));
}

}  // namespace
