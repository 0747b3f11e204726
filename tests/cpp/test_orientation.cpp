#include <gco/orientation.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>

#include "expect_invalid.hpp"
#include "tube_fixtures.hpp"

using namespace gco;
using gco::tubes::kPi;

namespace {

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);  // sign-invariant
}

Eigen::Quaterniond random_quaternion(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Vector4d v(g(rng), g(rng), g(rng), g(rng));
  v.normalize();
  return Eigen::Quaterniond(v(3), v(0), v(1), v(2));
}

TEST(AverageQuaternion, TwoQuaternionsGiveTheGeodesicMidpoint) {
  // Independent truth: for two unit quaternions with q1·q2 > 0 and equal weights, the top
  // eigenvector of q1q1ᵀ + q2q2ᵀ is (q1 + q2)/|q1 + q2|, the slerp midpoint.
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    std::mt19937_64 rng(seed);
    Eigen::Quaterniond a = random_quaternion(rng), b = random_quaternion(rng);
    Quaternions q(2, 4);
    set_quaternion(q, 0, a);
    set_quaternion(q, 1, b);
    const Eigen::Quaterniond avg = average_quaternion(q);
    EXPECT_LT(angle_between(avg, a.slerp(0.5, b)), 1e-9) << "seed " << seed;
    // Sign invariance: flip either.
    q.row(1) = -q.row(1);
    EXPECT_LT(angle_between(average_quaternion(q), avg), 1e-9);
    EXPECT_GE(average_quaternion(q).w(), 0.0);
  }
}

TEST(AverageQuaternion, WeightedAboutOneAxisIsTheCentreOfASymmetricSet) {
  // Rotations about one axis by c ± d_i with weights symmetric in ±: the average is c exactly.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
    const double c = 2 * kPi * u(rng);
    Quaternions q(6, 4);
    Eigen::VectorXd w(6);
    for (int i = 0; i < 3; ++i) {
      const double d = 0.4 * u(rng), wi = 0.1 + u(rng);
      set_quaternion(q, 2 * i, Eigen::Quaterniond(Eigen::AngleAxisd(c + d, axis)));
      set_quaternion(q, 2 * i + 1, Eigen::Quaterniond(Eigen::AngleAxisd(c - d, axis)));
      w(2 * i) = w(2 * i + 1) = wi;
    }
    EXPECT_LT(angle_between(average_quaternion(q, w), Eigen::Quaterniond(Eigen::AngleAxisd(c, axis))), 1e-9);
  }
}

TEST(AverageQuaternion, ErrorsNameTheProblem) {
  EXPECT_THROW(average_quaternion(Quaternions(0, 4)), std::invalid_argument);
  Quaternions q(2, 4);
  q << 0, 0, 0, 1, 0, 0, 1, 0;
  EXPECT_THROW(average_quaternion(q, Eigen::Vector2d(1.0, 0.0)), std::invalid_argument);
  EXPECT_THROW(average_quaternion(q, Eigen::Vector2d(1.0, -1.0)), std::invalid_argument);
  EXPECT_THROW(average_quaternion(q, Eigen::Vector3d(1.0, 1.0, 1.0)), std::invalid_argument);
  Quaternions zero = Quaternions::Zero(1, 4);
  EXPECT_THROW(average_quaternion(zero), std::invalid_argument);
  q(0, 0) = std::nan("");
  EXPECT_THROW(average_quaternion(q), std::invalid_argument);
  try {
    average_quaternion(Quaternions(0, 4));
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos);
  }
}

// A tube pinched at u = 0.3 whose demos also meet at the end (as after translation to a target).
double pinched_radius(double u) {
  return 0.05 * (1.0 - 0.6 * std::exp(-std::pow((u - 0.3) / 0.05, 2))) * std::min(1.0, (1.0 - u) / 0.03);
}

TEST(InsertionPoint, NarrowestSectionInsideTheWindow) {
  const int n = 500;
  const auto gc = GeneralizedCylinder::encode(
      tubes::tube(tubes::straight_line(), 4, n, pinched_radius));
  // Brute force on the analytic radius, inside the default window.
  auto brute = [&](double begin, double end) {
    Eigen::Index best = -1;
    double area = 1e300;
    for (Eigen::Index s = static_cast<Eigen::Index>(std::floor(begin * (n - 1)));
         s <= static_cast<Eigen::Index>(std::ceil(end * (n - 1))); ++s) {
      const double a = kPi * std::pow(std::max(pinched_radius(double(s) / (n - 1)), 1e-3), 2);
      if (a < area) {
        area = a;
        best = s;
      }
    }
    return best;
  };
  const Eigen::Index s_hat = insertion_point(gc);
  EXPECT_NEAR(double(s_hat), double(brute(0.05, 0.95)), 1.0);
  EXPECT_NEAR(double(s_hat), 0.3 * (n - 1), 1.0);
  // Without the window the shared end wins; a window excluding the pinch gives its edge.
  EXPECT_GT(insertion_point(gc, {0.0, 1.0}), static_cast<Eigen::Index>(0.97 * (n - 1)));
  const Eigen::Index edge = insertion_point(gc, {0.4, 0.9});
  EXPECT_GE(edge, static_cast<Eigen::Index>(std::floor(0.4 * (n - 1))));
  EXPECT_LE(edge, static_cast<Eigen::Index>(std::ceil(0.9 * (n - 1))));
  EXPECT_NEAR(double(edge), double(brute(0.4, 0.9)), 1.0);
  EXPECT_THROW(insertion_point(gc, {0.5, 0.5}), std::invalid_argument);
  EXPECT_THROW(insertion_point(gc, {-0.1, 0.5}), std::invalid_argument);
}

TEST(CriticalOrientations, PoliciesPickTheRightIndices) {
  const int n = 400;
  const auto set = tubes::tube(tubes::straight_line(), 4, n, pinched_radius);
  const auto gc = GeneralizedCylinder::encode(set);
  const Eigen::Index s_hat = insertion_point(gc);
  // The fixture's orientations average to a rotation about z by 0.5u at every section.
  auto truth = [&](Eigen::Index s) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * double(s) / (n - 1), Eigen::Vector3d::UnitZ()));
  };

  CriticalOptions single;
  const auto one = critical_orientations(gc, single);
  ASSERT_EQ(one.indices.size(), 1u);
  EXPECT_EQ(one.indices[0], s_hat);
  EXPECT_EQ(one.insertion, s_hat);
  EXPECT_LT(angle_between(quaternion_at(one.orientations, 0), truth(s_hat)), 1e-9);

  // Installation plane z = 1.2 (the line runs z = 0 .. 1.5), half diagonal 0.2 m.
  CriticalOptions near;
  near.policy = CriticalPolicy::NearPlane;
  near.plane_point = Eigen::Vector3d(3, 4, 1.2);
  near.plane_normal = Eigen::Vector3d(0, 0, -2);
  near.component_half_diagonal = 0.2;
  std::set<Eigen::Index> brute;
  for (Eigen::Index s = 0; s < n; ++s) {
    if (std::abs(gc.axis()(s, 2) - 1.2) <= 0.2) brute.insert(s);
  }
  const auto all = critical_orientations(gc, near);
  std::set<Eigen::Index> got(all.indices.begin(), all.indices.end());
  std::set<Eigen::Index> expect = brute;
  expect.insert(s_hat);
  EXPECT_EQ(got, expect);
  EXPECT_EQ(all.orientations.rows(), static_cast<Eigen::Index>(all.indices.size()));
  for (std::size_t j = 0; j < all.indices.size(); ++j) {
    EXPECT_LT(angle_between(quaternion_at(all.orientations, Eigen::Index(j)), truth(all.indices[j])), 1e-9);
    if (j > 0) {
      EXPECT_GT(all.indices[j], all.indices[j - 1]);
    }
  }

  for (Eigen::Index k : {1, 10, 100}) {
    near.k = k;
    const auto some = critical_orientations(gc, near);
    std::set<Eigen::Index> chosen(some.indices.begin(), some.indices.end());
    chosen.erase(s_hat);
    EXPECT_EQ(static_cast<Eigen::Index>(chosen.size()), std::min<Eigen::Index>(k, brute.size()));
    for (Eigen::Index i : chosen) EXPECT_TRUE(brute.count(i));
    if (k > 1) {  // spread evenly: both ends of the near-plane run are chosen
      EXPECT_TRUE(chosen.count(*brute.begin()));
      EXPECT_TRUE(chosen.count(*brute.rbegin()));
    }
  }

  // A trajectory covering the last 300 sections: indices are waypoint indices.
  const Positions traj = gc.axis().bottomRows(300);
  near.k = 0;
  const auto on_traj = critical_orientations(gc, near, &traj);
  EXPECT_EQ(on_traj.insertion, s_hat - 100);
  for (std::size_t j = 0; j < on_traj.indices.size(); ++j) {
    EXPECT_LT(angle_between(quaternion_at(on_traj.orientations, Eigen::Index(j)),
                            truth(on_traj.indices[j] + 100)), 1e-9);
  }

  CriticalOptions every;
  every.policy = CriticalPolicy::EverySection;
  const auto each = critical_orientations(gc, every);
  ASSERT_EQ(each.indices.size(), std::size_t(n));
  for (Eigen::Index s = 0; s < n; s += 37) {
    EXPECT_EQ(each.indices[std::size_t(s)], s);
    EXPECT_LT(angle_between(quaternion_at(each.orientations, s), truth(s)), 1e-9);
  }

  near.plane_normal.setZero();
  EXPECT_THROW(critical_orientations(gc, near), std::invalid_argument);
  AlignedSet no_q = set;
  no_q.orientations.clear();
  EXPECT_THROW(critical_orientations(GeneralizedCylinder::encode(no_q), single), std::invalid_argument);
  const Positions too_long = Positions::Zero(n + 1, 3);
  EXPECT_THROW(critical_orientations(gc, every, &too_long), std::invalid_argument);
}

TEST(CriticalOrientations, AdaptiveKeysStayOutOfTheAnchoredRows) {
  const int n = 400;
  const auto set = tubes::tube(tubes::straight_line(), 4, n, pinched_radius);
  const auto gc = GeneralizedCylinder::encode(set);
  const Eigen::Index s_hat = insertion_point(gc);
  CriticalOptions o;
  o.policy = CriticalPolicy::NearPlane;
  o.spread = Spread::Adaptive;
  o.k = 5;
  o.component_half_diagonal = 10.0;  // every section is near the plane
  // The demos turn 0.5 rad about z; the profile ends on a seat a quarter turn beyond theirs (a
  // square tile's equivalent yaw), so the slerp toward it departs most just before the end.
  o.profile_start = Eigen::Quaterniond::Identity();
  o.profile_final = Eigen::Quaterniond(Eigen::AngleAxisd(0.5 + M_PI / 2, Eigen::Vector3d::UnitZ()));
  auto chosen = [&](const CriticalOptions& opts) {
    auto idx = critical_orientations(gc, opts).indices;
    idx.erase(std::remove(idx.begin(), idx.end(), s_hat), idx.end());
    return idx;
  };
  // Between keys on the demos' uniform turn the slerp is exact, so one key ends the search:
  // next to the final key, where the slerp toward the far seat departs most ...
  const auto free_keys = chosen(o);
  ASSERT_EQ(free_keys.size(), 1u);
  EXPECT_EQ(free_keys.front(), n - 2);
  // ... or, when the last 50 rows are the anchoring's, just before them.
  o.anchored_from = n - 50;
  const auto keys = chosen(o);
  ASSERT_EQ(keys.size(), 1u);
  EXPECT_EQ(keys.front(), n - 51);
  o.anchored_from = -2;
  EXPECT_THROW(critical_orientations(gc, o), std::invalid_argument);
}

TEST(OrientationProfile, PassesThroughTheCriticalOrientations) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    std::mt19937_64 rng(seed);
    const Eigen::Index n = 200;
    CriticalOrientations c;
    c.indices = {20, 75, 76, 150};
    c.orientations.resize(4, 4);
    for (int j = 0; j < 4; ++j) set_quaternion(c.orientations, j, random_quaternion(rng));
    const Eigen::Quaterniond start = random_quaternion(rng), final = random_quaternion(rng);
    const Quaternions prof = orientation_profile(n, start, c, final);
    ASSERT_EQ(prof.rows(), n);
    EXPECT_LT(angle_between(quaternion_at(prof, 0), start), 1e-9);
    EXPECT_LT(angle_between(quaternion_at(prof, n - 1), final), 1e-9);
    for (int j = 0; j < 4; ++j) {
      EXPECT_LT(angle_between(quaternion_at(prof, c.indices[j]), quaternion_at(c.orientations, j)), 1e-9);
    }
    // Geodesic between keys: distances from both keys add up to the key distance.
    const Eigen::Quaterniond a = quaternion_at(c.orientations, 0), b = quaternion_at(c.orientations, 1);
    for (Eigen::Index i = 21; i < 75; i += 7) {
      const Eigen::Quaterniond p = quaternion_at(prof, i);
      EXPECT_NEAR(angle_between(a, p) + angle_between(p, b), angle_between(a, b), 1e-9);
      EXPECT_NEAR(angle_between(a, p), angle_between(a, b) * double(i - 20) / 55.0, 1e-9);
    }
    for (Eigen::Index i = 1; i < n; ++i) {
      EXPECT_NEAR(prof.row(i).norm(), 1.0, 1e-12);
      EXPECT_GE(prof.row(i).dot(prof.row(i - 1)), 0.0);  // no sign jumps
    }
  }
  // A critical orientation at 0 wins over start.
  CriticalOrientations c0;
  c0.indices = {0};
  c0.orientations.resize(1, 4);
  set_quaternion(c0.orientations, 0, Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitX())));
  const Quaternions p0 = orientation_profile(10, Eigen::Quaterniond::Identity(), c0, Eigen::Quaterniond::Identity());
  EXPECT_LT(angle_between(quaternion_at(p0, 0), quaternion_at(c0.orientations, 0)), 1e-12);
  // Errors.
  CriticalOrientations bad = c0;
  bad.indices = {12};
  EXPECT_THROW(orientation_profile(10, Eigen::Quaterniond::Identity(), bad, Eigen::Quaterniond::Identity()), std::invalid_argument);
  bad.indices = {3, 3};
  bad.orientations.resize(2, 4);
  bad.orientations << 0, 0, 0, 1, 0, 0, 0, 1;
  EXPECT_THROW(orientation_profile(10, Eigen::Quaterniond::Identity(), bad, Eigen::Quaterniond::Identity()), std::invalid_argument);
  EXPECT_THROW(orientation_profile(0, Eigen::Quaterniond::Identity(), c0, Eigen::Quaterniond::Identity()), std::invalid_argument);
}

}  // namespace

// ---------------------------------------------------------------- adaptive key placement

namespace {

gco::Quaternions about_z(const std::vector<double>& angles) {
  gco::Quaternions q(static_cast<Eigen::Index>(angles.size()), 4);
  for (std::size_t i = 0; i < angles.size(); ++i) {
    gco::set_quaternion(q, static_cast<Eigen::Index>(i),
                        Eigen::Quaterniond(Eigen::AngleAxisd(angles[i], Eigen::Vector3d::UnitZ())));
  }
  return q;
}

}  // namespace

TEST(PlaceKeys, FindsTheCornersOfARampAndStops) {
  // Level until 50, a 90° turn by 60, level after: two keys reproduce it exactly.
  std::vector<double> angle(100);
  for (int i = 0; i < 100; ++i) {
    angle[static_cast<std::size_t>(i)] = i <= 50 ? 0.0 : i >= 60 ? gco::tubes::kPi / 2
                                                                : gco::tubes::kPi / 2 * (i - 50) / 10.0;
  }
  const gco::Quaternions ref = about_z(angle);
  std::vector<Eigen::Index> all(100);
  for (int i = 0; i < 100; ++i) all[static_cast<std::size_t>(i)] = i;
  const Eigen::Quaterniond start = gco::quaternion_at(ref, 0), final = gco::quaternion_at(ref, 99);
  const auto keys = gco::place_keys(ref, all, 10, start, final);
  EXPECT_EQ(keys, (std::vector<Eigen::Index>{50, 60}));
  // The profile through those keys is the reference everywhere.
  gco::CriticalOrientations c;
  c.indices = keys;
  c.orientations.resize(2, 4);
  c.orientations.row(0) = ref.row(50);
  c.orientations.row(1) = ref.row(60);
  const gco::Quaternions profile = gco::orientation_profile(100, start, c, final);
  for (int i = 0; i < 100; ++i) {
    EXPECT_LT(gco::quaternion_at(profile, i).angularDistance(gco::quaternion_at(ref, i)), 1e-9) << i;
  }
}

TEST(PlaceKeys, PutsMoreKeysWhereTheOrientationTurnsFastest) {
  // A smooth 90° turn concentrated around waypoint 300 of 1000 (logistic, width 15).
  const int n = 1000;
  std::vector<double> angle(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    angle[static_cast<std::size_t>(i)] = gco::tubes::kPi / 2 / (1.0 + std::exp(-(i - 300) / 15.0));
  }
  const gco::Quaternions ref = about_z(angle);
  std::vector<Eigen::Index> all(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) all[static_cast<std::size_t>(i)] = i;
  const auto keys = gco::place_keys(ref, all, 10, gco::quaternion_at(ref, 0),
                                    gco::quaternion_at(ref, n - 1), {700});
  ASSERT_EQ(keys.size(), 11u);  // 10 placed + the forced one
  EXPECT_NE(std::find(keys.begin(), keys.end(), 700), keys.end());
  int in_turn = 0;
  for (const auto k : keys) in_turn += (k >= 225 && k <= 375) ? 1 : 0;
  // 15 % of the path holds nearly all the turn, and most of the keys.
  EXPECT_GE(in_turn, 7);
  // The worst departure left is far below an even spread's.
  auto worst = [&](const std::vector<Eigen::Index>& idx) {
    gco::CriticalOrientations c;
    c.indices = idx;
    c.orientations.resize(static_cast<Eigen::Index>(idx.size()), 4);
    for (std::size_t j = 0; j < idx.size(); ++j) c.orientations.row(static_cast<Eigen::Index>(j)) = ref.row(idx[j]);
    const auto p = gco::orientation_profile(n, gco::quaternion_at(ref, 0), c, gco::quaternion_at(ref, n - 1));
    double w = 0;
    for (int i = 0; i < n; ++i) w = std::max(w, gco::quaternion_at(p, i).angularDistance(gco::quaternion_at(ref, i)));
    return w;
  };
  std::vector<Eigen::Index> even;
  for (int j = 0; j < 10; ++j) even.push_back(std::lround(j * (n - 1) / 9.0));
  even.push_back(700);
  std::sort(even.begin(), even.end());
  even.erase(std::unique(even.begin(), even.end()), even.end());
  EXPECT_LT(worst(keys), 0.5 * worst(even));
}

TEST(PlaceKeys, RejectsBadInput) {
  const gco::Quaternions ref = about_z({0.0, 0.1, 0.2});
  const Eigen::Quaterniond id = Eigen::Quaterniond::Identity();
  EXPECT_THROW(gco::place_keys(ref, {5}, 1, id, id), std::invalid_argument);
  EXPECT_THROW(gco::place_keys(ref, {1}, -1, id, id), std::invalid_argument);
  EXPECT_THROW(gco::place_keys(gco::Quaternions(0, 4), {}, 1, id, id), std::invalid_argument);
  EXPECT_THROW(gco::place_keys(gco::Quaternions::Zero(3, 4), {1}, 1, id, id), std::invalid_argument);
}

// ---------------------------------------------------------------- bounded sizes (issue 26)

TEST(OrientationProfile, AWaypointCountBeyondTheBoundIsAnInvalidArgumentNotAnAllocation) {
  // n used to be allocated as asked: 2^31 waypoints (68 GB) ended in std::bad_alloc.
  const CriticalOrientations none;
  const Eigen::Quaterniond a = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond b(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()));
  for (const Eigen::Index n : {Eigen::Index{0}, Eigen::Index{-3}, kMaxWaypoints + 1,
                               Eigen::Index{1} << 31, std::numeric_limits<Eigen::Index>::max()}) {
    gco::test::expect_invalid([&] { orientation_profile(n, a, none, b); },
                              {"orientation_profile: n", "[1, 1000000]", "got " + std::to_string(n)});
  }
  // At the bound the profile is still the slerp from start to final.
  const Quaternions p = orientation_profile(kMaxWaypoints, a, none, b);
  ASSERT_EQ(p.rows(), kMaxWaypoints);
  for (const Eigen::Index i : {Eigen::Index{0}, kMaxWaypoints / 3, kMaxWaypoints - 1}) {
    const double t = static_cast<double>(i) / static_cast<double>(kMaxWaypoints - 1);
    EXPECT_LT(angle_between(quaternion_at(p, i), a.slerp(t, b)), 1e-9) << i;
  }
}

TEST(PlaceKeys, KBeyondTheBoundIsAnInvalidArgument) {
  const gco::Quaternions ref = about_z({0.0, 0.1, 0.4, 0.2, 0.0});
  const Eigen::Quaterniond id = Eigen::Quaterniond::Identity();
  for (const Eigen::Index k : {kMaxWaypoints + 1, std::numeric_limits<Eigen::Index>::max()}) {
    gco::test::expect_invalid([&] { gco::place_keys(ref, {1, 2, 3}, k, id, id); },
                              {"place_keys: k", "[0, 1000000]", "got " + std::to_string(k)});
  }
  // k at the bound is "as many as help": the candidates that depart, then it stops.
  EXPECT_EQ(gco::place_keys(ref, {1, 2, 3}, kMaxWaypoints, id, id),
            gco::place_keys(ref, {1, 2, 3}, 3, id, id));
}

TEST(CriticalOrientations, KBeyondTheBoundIsAnInvalidArgument) {
  const auto gc = GeneralizedCylinder::encode(tubes::tube(tubes::straight_line(), 4, 60, pinched_radius));
  CriticalOptions o;
  o.policy = CriticalPolicy::NearPlane;
  o.plane_point = Eigen::Vector3d(0, 0, 1.2);
  o.component_half_diagonal = 0.2;
  o.k = kMaxWaypoints + 1;
  gco::test::expect_invalid([&] { critical_orientations(gc, o); },
                            {"CriticalOptions.k", "[0, 1000000]", "got 1000001"});
  // k = the bound takes every near-plane waypoint, as k = 0 does.
  o.k = kMaxWaypoints;
  const auto all_k = critical_orientations(gc, o);
  o.k = 0;
  const auto all = critical_orientations(gc, o);
  EXPECT_EQ(all_k.indices, all.indices);
  EXPECT_GT(all.indices.size(), 3u);
  EXPECT_TRUE(all_k.orientations.isApprox(all.orientations));
}
