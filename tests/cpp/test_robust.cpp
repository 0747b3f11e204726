// The robust steps for imperfect demonstrations: smoothing, outlier rejection, the disagreement
// warning (preprocessing) and goal anchoring (planner).
#include <gco/planner.hpp>
#include <gco/preprocessing.hpp>
#include <gtest/gtest.h>

#include "fixtures.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace {

constexpr double kPi = 3.14159265358979323846;
using Eigen::Index;
using gco::Demonstration;

// ------------------------------------------------------------------------------- smoothing
// A known curve: a rising helix while the tool turns about a slowly tilting axis, 50 Hz.
Demonstration helix(Index n, double noise_m, double noise_rad, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Demonstration d;
  d.time = Eigen::VectorXd::LinSpaced(n, 0.0, static_cast<double>(n - 1) / 50.0);
  d.positions.resize(n, 3);
  d.orientations.resize(n, 4);
  for (Index i = 0; i < n; ++i) {
    const double t = d.time(i);
    d.positions.row(i) << 0.3 * std::cos(0.6 * t), 0.3 * std::sin(0.6 * t), 1.0 + 0.15 * t;
    const Eigen::Vector3d axis(std::sin(0.2 * t), 0.3, std::cos(0.2 * t));
    Eigen::Quaterniond q(Eigen::AngleAxisd(0.4 * std::sin(0.5 * t), axis.normalized()));
    if (noise_m > 0) d.positions.row(i) += noise_m * Eigen::RowVector3d(g(rng), g(rng), g(rng));
    if (noise_rad > 0) {
      const Eigen::Vector3d r = noise_rad * Eigen::Vector3d(g(rng), g(rng), g(rng));
      q = Eigen::Quaterniond(Eigen::AngleAxisd(r.norm(), r.normalized())) * q;
    }
    gco::set_quaternion(d.orientations, i, q.normalized());
  }
  return d;
}

struct Errors {
  double position = 0, angle = 0, max_position = 0, max_angle = 0;
};

Errors errors(const Demonstration& a, const Demonstration& truth) {
  Errors e;
  for (Index i = 0; i < a.size(); ++i) {
    const double d = (a.positions.row(i) - truth.positions.row(i)).norm();
    const double r = gco::rotation_angle(gco::quaternion_at(a.orientations, i),
                                         gco::quaternion_at(truth.orientations, i));
    e.position += d * d;
    e.angle += r * r;
    e.max_position = std::max(e.max_position, d);
    e.max_angle = std::max(e.max_angle, r);
  }
  e.position = std::sqrt(e.position / static_cast<double>(a.size()));
  e.angle = std::sqrt(e.angle / static_cast<double>(a.size()));
  return e;
}

TEST(Smoothing, NoiseDropsAtLeastThreefoldOnAKnownCurve) {
  const Demonstration clean = helix(600, 0, 0, 0);
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    for (const double noise : {1e-3, 3e-3}) {
      const Demonstration noisy = helix(600, noise, noise, seed);  // noise m and rad
      const gco::Smoothed s = gco::smooth(noisy);
      const Errors before = errors(noisy, clean), after = errors(s.demo, clean);
      EXPECT_LT(after.position, before.position / 3) << "seed " << seed << " noise " << noise;
      EXPECT_LT(after.angle, before.angle / 3) << "seed " << seed << " noise " << noise;
      // What was removed is an estimate of the noise (per-sample rms: sqrt(3) sigma).
      EXPECT_NEAR(s.rms_position, std::sqrt(3.0) * noise, 0.3 * noise);
      EXPECT_GT(s.strength_position, 0.0);
      for (Index i = 0; i < s.demo.size(); ++i) {
        ASSERT_NEAR(s.demo.orientations.row(i).norm(), 1.0, 1e-12);
      }
      EXPECT_EQ(s.demo.time, noisy.time);
    }
  }
}

TEST(Smoothing, LeavesACleanCurveWithinATenthOfAMillimetre) {
  const Demonstration clean = helix(600, 0, 0, 0);
  const Errors e = errors(gco::smooth(clean).demo, clean);
  EXPECT_LT(e.max_position, 1e-4);
  EXPECT_LT(e.max_angle, 1e-4);  // rad
}

TEST(Smoothing, ShortDemosAndZeroPeriodAreLeftAlone) {
  const Demonstration d = helix(4, 1e-3, 0, 3);
  EXPECT_EQ(gco::smooth(d).demo.positions, d.positions);
  const Demonstration e = helix(100, 1e-3, 0, 3);
  EXPECT_EQ(gco::smooth(e, 0.0).demo.positions, e.positions);
  EXPECT_THROW(gco::smooth(e, std::nan("")), std::invalid_argument);
}

// ------------------------------------------------------------------------ outlier rejection
// Demonstrations of one seat (0, 0, 2.8): each picks up 0.1-0.3 m to the side and 1.2 m lower,
// rises with its own timing and detour, tilts on the way and ends seated within +-1.5 mm.
enum class Outlier { None, Shifted, OtherCell, Failed };

Demonstration approach(std::mt19937_64& rng, Outlier kind) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::RowVector3d seat(0.0, 0.0, 2.8);
  const double r = 0.1 + 0.2 * u(rng), a = -0.6 + 1.2 * u(rng);
  const Eigen::RowVector3d start = seat + Eigen::RowVector3d(r * std::cos(a), r * std::sin(a), -1.2);
  const Eigen::RowVector3d end = seat + Eigen::RowVector3d(3e-3 * (u(rng) - 0.5), 3e-3 * (u(rng) - 0.5), 0);
  const Eigen::RowVector3d detour(0.05 * g(rng), 0.05 * g(rng), 0.0);
  const double tilt = 0.7 + 0.1 * u(rng);
  const Index n = 400 + static_cast<Index>(200 * u(rng));
  const double power = 0.8 + 0.4 * u(rng);
  Demonstration d;
  d.time = Eigen::VectorXd::LinSpaced(n, 0.0, static_cast<double>(n - 1) / 50.0);
  d.positions.resize(n, 3);
  d.orientations.resize(n, 4);
  for (Index i = 0; i < n; ++i) {
    const double s = std::pow(static_cast<double>(i) / static_cast<double>(n - 1), power);
    const double w = s * s * (3 - 2 * s);
    Eigen::RowVector3d p = (1 - w) * start + w * end + std::sin(kPi * s) * detour;
    if (kind == Outlier::Failed && s > 0.7) p.z() -= 0.4 * (s - 0.7);  // pulled back down
    p += 1e-3 * Eigen::RowVector3d(g(rng), g(rng), g(rng));
    d.positions.row(i) = p;
    const double angle = tilt * std::sin(kPi * std::min(1.0, 1.25 * s));
    gco::set_quaternion(d.orientations, i, Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d(0.6, 0.8, 0))));
  }
  if (kind == Outlier::Shifted) d.positions.rowwise() += Eigen::RowVector3d(0.15 * std::cos(a), 0.15 * std::sin(a), 0);
  if (kind == Outlier::OtherCell) d.positions.col(1).array() += 0.6;
  return d;
}

gco::PreprocessOptions small() {
  gco::PreprocessOptions o;
  o.samples = 300;
  return o;
}

TEST(OutlierRejection, FindsThePlantedOutlierIn99Of100Trials) {
  int found = 0;
  for (std::uint64_t trial = 0; trial < 100; ++trial) {
    std::mt19937_64 rng(1000 + trial);
    const auto kind = static_cast<Outlier>(1 + trial % 3);
    const std::size_t planted = static_cast<std::size_t>(rng() % 4);
    std::vector<Demonstration> demos;
    for (std::size_t k = 0; k < 4; ++k) demos.push_back(approach(rng, k == planted ? kind : Outlier::None));
    const auto r = gco::preprocess(demos, small());
    if (r.report.dropped.size() == 1 && r.report.dropped[0] == static_cast<Index>(planted)) {
      ++found;
      EXPECT_EQ(r.aligned.demonstrations(), 3u);
      EXPECT_EQ(r.report.kept.size(), 3u);
      ASSERT_EQ(r.report.drop_reasons.size(), 1u);
      EXPECT_NE(r.report.drop_reasons[0].find("demonstration " + std::to_string(planted)), std::string::npos);
    }
  }
  EXPECT_GE(found, 99);
}

TEST(OutlierRejection, DropsNothingFromFourCleanDemonstrations) {
  for (std::uint64_t trial = 0; trial < 100; ++trial) {
    std::mt19937_64 rng(5000 + trial);
    std::vector<Demonstration> demos;
    for (int k = 0; k < 4; ++k) demos.push_back(approach(rng, Outlier::None));
    const auto r = gco::preprocess(demos, small());
    EXPECT_TRUE(r.report.dropped.empty()) << "trial " << trial << ": " << r.report.drop_reasons[0];
    EXPECT_EQ(r.aligned.demonstrations(), 4u);
    EXPECT_TRUE(r.report.warnings.empty()) << r.report.warnings[0];
  }
}

TEST(OutlierRejection, OffKeepsEveryDemonstration) {
  std::mt19937_64 rng(7);
  std::vector<Demonstration> demos;
  for (int k = 0; k < 4; ++k) demos.push_back(approach(rng, k == 2 ? Outlier::Shifted : Outlier::None));
  auto o = small();
  o.reject_outliers = false;
  o.max_disagreement = 0;  // no error: the shifted demo is kept on purpose
  const auto r = gco::preprocess(demos, o);
  EXPECT_EQ(r.aligned.demonstrations(), 4u);
  EXPECT_TRUE(r.report.dropped.empty());
  ASSERT_FALSE(r.report.warnings.empty());
  EXPECT_NE(r.report.warnings[0].find("demonstration 2"), std::string::npos) << r.report.warnings[0];
}

TEST(Disagreement, EndsApartBeyondTheOpeningWarn) {
  std::mt19937_64 rng(11);
  std::vector<Demonstration> demos;
  for (int k = 0; k < 4; ++k) demos.push_back(approach(rng, Outlier::None));
  // Two end 7 mm either side of the seat: within the outlier floor, beyond the opening.
  for (int k : {0, 1}) {
    const Index n = demos[k].size();
    for (Index i = n - 100; i < n; ++i) {
      demos[k].positions(i, 0) += (k == 0 ? 7e-3 : -7e-3) * static_cast<double>(i - (n - 100)) / 99.0;
    }
  }
  const auto r = gco::preprocess(demos, small());
  EXPECT_TRUE(r.report.dropped.empty());
  ASSERT_EQ(r.report.warnings.size(), 1u);
  EXPECT_NE(r.report.warnings[0].find("opening"), std::string::npos) << r.report.warnings[0];
}

// ------------------------------------------------------------------------------ bad input
std::string error_of(const std::vector<Demonstration>& demos) {
  try {
    gco::preprocess(demos, small());
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(RobustBadInput, FewerThanThreeConsistentDemosLeftNamesTheOutlier) {
  std::mt19937_64 rng(21);
  std::vector<Demonstration> demos;
  for (int k = 0; k < 3; ++k) demos.push_back(approach(rng, k == 1 ? Outlier::OtherCell : Outlier::None));
  const std::string e = error_of(demos);
  EXPECT_NE(e.find("demonstration 1"), std::string::npos) << e;
  EXPECT_NE(e.find("3 or more"), std::string::npos) << e;
}

TEST(RobustBadInput, AllDemosDisagreeingIsAnErrorNamingOne) {
  std::mt19937_64 rng(22);
  std::vector<Demonstration> demos;
  for (int k = 0; k < 4; ++k) {
    demos.push_back(approach(rng, Outlier::None));
    demos.back().positions.col(0).array() += 0.6 * k;  // four different cells
  }
  const std::string e = error_of(demos);
  EXPECT_NE(e.find("demonstration "), std::string::npos) << e;
  EXPECT_NE(e.find("one target"), std::string::npos) << e;
}

TEST(RobustBadInput, NanSampleNamesTheDemonstration) {
  std::mt19937_64 rng(23);
  std::vector<Demonstration> demos;
  for (int k = 0; k < 4; ++k) demos.push_back(approach(rng, Outlier::None));
  demos[2].orientations(17, 1) = std::nan("");
  EXPECT_NE(error_of(demos).find("demonstration 2"), std::string::npos) << error_of(demos);
  gco::PreprocessOptions o = small();
  o.min_demonstrations = 0;
  EXPECT_THROW(gco::preprocess({demos[0], demos[1], demos[3]}, o), std::invalid_argument);
  o = small();
  o.outlier_threshold = -1;
  EXPECT_THROW(gco::preprocess({demos[0], demos[1], demos[3]}, o), std::invalid_argument);
}

// ---------------------------------------------------------------------------- goal anchoring
// Four demos around a vertical axis in front of the robot, narrowing toward the seat but ending
// spread by a few millimetres around it (as imperfect demonstrations do), yawed by yaw0 at the
// end and tilted on the way up.
gco::AlignedSet spread_tube(double yaw0) {
  gco::AlignedSet set;
  const Index n = 400;
  for (int i = 0; i < 4; ++i) {
    const double a = kPi / 2 * i + 0.3;
    gco::Positions p(n, 3);
    gco::Quaternions q(n, 4);
    for (Index s = 0; s < n; ++s) {
      const double u = static_cast<double>(s) / static_cast<double>(n - 1);
      const double radius = 0.06 * (1.0 - u) + 0.004 * u;
      p.row(s) << 1.3 + radius * std::cos(a) + 0.002, radius * std::sin(a), 1.7 + 0.5 * u;
      const Eigen::Quaterniond tilt(Eigen::AngleAxisd(0.4 * std::sin(kPi * u) + 0.01 * i, Eigen::Vector3d::UnitX()));
      gco::set_quaternion(q, s, Eigen::Quaterniond(Eigen::AngleAxisd(yaw0 * u, Eigen::Vector3d::UnitZ())) * tilt);
    }
    set.positions.push_back(p);
    set.orientations.push_back(q);
  }
  return set;
}

gco::Pose pose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  gco::Pose out;
  out.position = p;
  out.orientation = q;
  return out;
}

TEST(GoalAnchoring, EndsOnTheSeatFromAnyStartInTheCylinder) {
  const double yaw0 = 0.2;
  const auto set = spread_tube(yaw0);
  const auto gc = gco::GeneralizedCylinder::encode(set);
  const gco::Planner planner(gco::test::kr120(), gco::Scene());
  // The seat is 90° (a square tile's symmetry) from where the demos end: anchoring must take the
  // equivalent yaw nearest the demos' (yaw0 about z), not twist the tile by 90°.
  const Eigen::Vector3d seat(1.3, 0.0, 2.2);
  const Eigen::Quaterniond demos_end(Eigen::AngleAxisd(yaw0, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond seated = Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ())) * demos_end;
  for (const auto method : {gco::Method::GCO, gco::Method::GCOT}) {
    for (std::uint64_t k = 0; k < 12; ++k) {
      gco::PlannerOptions o;
      o.method = method;
      o.validate = false;
      o.critical.policy = gco::CriticalPolicy::EverySection;
      o.seat_symmetry = 4;
      const Index section = static_cast<Index>(k % 4) * 90;  // along the cylinder
      const Eigen::Vector3d p0 = gc.sample(section, 77 + k);
      const auto plan = planner.plan(set, pose(p0, gco::quaternion_at(set.orientations[0], section)),
                                     pose(seat, seated), o);
      const auto& end = plan.poses.back();
      EXPECT_LT((end.position - seat).norm(), 1e-4) << gco::to_string(method) << " start " << k;
      EXPECT_LT(end.orientation.angularDistance(demos_end) * 180 / kPi, 0.01) << gco::to_string(method);
      EXPECT_GT(plan.similarity_ratio, 0.0);
    }
  }
}

TEST(GoalAnchoring, KeepsTheReproductionBeforeTheFinalApproachAndCanBeSwitchedOff) {
  const auto set = spread_tube(0.0);
  const gco::Planner planner(gco::test::kr120(), gco::Scene());
  const Eigen::Vector3d seat(1.3, 0.0, 2.2);
  const Eigen::Quaterniond q = gco::quaternion_at(set.orientations[0], 399);
  gco::PlannerOptions o;
  o.method = gco::Method::GCO;
  o.validate = false;
  o.critical.policy = gco::CriticalPolicy::EverySection;
  const Eigen::Vector3d p0(1.33, 0.01, 1.7);
  const auto anchored = planner.plan(set, pose(p0, q), pose(seat, q), o);
  o.anchor_goal = false;
  const auto paper = planner.plan(set, pose(p0, q), pose(seat, q), o);
  ASSERT_EQ(anchored.poses.size(), paper.poses.size());
  // Without anchoring, Eq. 3-5 keep η to the end: the plan misses the seat by millimetres.
  EXPECT_GT((paper.poses.back().position - seat).norm(), 1e-3);
  EXPECT_LT((anchored.poses.back().position - seat).norm(), 1e-9);
  // Waypoints more than anchor_length + anchor_hold of axis before the end are untouched.
  for (std::size_t i = 0; i < 150; ++i) {
    EXPECT_LT((anchored.poses[i].position - paper.poses[i].position).norm(), 1e-12) << i;
  }
  o.anchor_length = 0;
  EXPECT_THROW(planner.plan(set, pose(p0, q), pose(seat, q), o), std::invalid_argument);
}

TEST(GoalAnchoring, TheFinalApproachRunsDownTheSeatsNormalLine) {
  // One demonstration slides 8 mm sideways over its last 40 samples (where the worker let go):
  // the demos' mean drifts 2 mm there, more than a tile has between webs.
  auto set = spread_tube(0.0);
  auto& slid = set.positions[1];
  const Index n = slid.rows();
  for (Index s = n - 40; s < n; ++s) slid(s, 1) += 0.008 * static_cast<double>(s - (n - 40)) / 39.0;
  const gco::Planner planner(gco::test::kr120(), gco::Scene());
  const Eigen::Vector3d seat(1.3, 0.0, 2.2);
  const Eigen::Quaterniond q = gco::quaternion_at(set.orientations[0], n - 1);
  gco::PlannerOptions o;
  o.method = gco::Method::GCO;
  o.validate = false;
  o.critical.policy = gco::CriticalPolicy::EverySection;
  const auto plan = planner.plan(set, pose(Eigen::Vector3d(1.33, 0.01, 1.7), q), pose(seat, q), o);
  ASSERT_EQ(plan.status, gco::PlanStatus::Ok) << gco::to_string(plan.status);
  double remaining = 0.0, worst = 0.0;
  int held = 0;
  for (std::size_t i = plan.poses.size() - 1; i > 0; --i) {
    if (remaining < o.anchor_hold - 1e-3) {  // the held rows: on the line, whatever the mean does
      const Eigen::Vector3d d = plan.poses[i].position - seat;
      worst = std::max(worst, std::hypot(d.x(), d.y()));
      ++held;
    }
    remaining += (plan.poses[i].position - plan.poses[i - 1].position).norm();
  }
  EXPECT_GT(held, 10);
  EXPECT_LT(worst, 1e-9);
  // Before the anchoring the demos' own lateral motion is kept.
  o.anchor_goal = false;
  const auto paper = planner.plan(set, pose(Eigen::Vector3d(1.33, 0.01, 1.7), q), pose(seat, q), o);
  const Eigen::Vector3d drift = paper.poses.back().position - paper.poses[paper.poses.size() - 20].position;
  EXPECT_GT(std::hypot(drift.x(), drift.y()), 5e-4);
}

}  // namespace
