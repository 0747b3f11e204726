// 02_plan: the GCO pipeline from C++ alone. Four demonstrations (here synthesised: a tile lifted
// 0.5 m while it tilts 30 degrees, each from a different start) are preprocessed, encoded and
// planned from a new start with critical orientations on every near-plane waypoint, solved for
// the arm and validated against a duct in an FCL scene. Exit code 0 when the plan is valid.
//   usage: 02_plan <robot.urdf>
#include <gco/gco.hpp>

#include <cmath>
#include <cstdio>
#include <exception>
#include <vector>

namespace {

gco::Demonstration demonstration(double dx, double dy, int samples) {
  gco::Demonstration d;
  d.time = Eigen::VectorXd::LinSpaced(samples, 0.0, 8.0);
  d.positions.resize(samples, 3);
  d.orientations.resize(samples, 4);
  for (int i = 0; i < samples; ++i) {
    const double u = static_cast<double>(i) / (samples - 1);
    // From (1.3 + dx, dy, 1.7) to a shared target (1.3, 0, 2.2): demos converge there.
    d.positions.row(i) << 1.3 + dx * (1 - u), dy * (1 - u), 1.7 + 0.5 * u;
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.52 * std::sin(3.14159 * u), Eigen::Vector3d::UnitX()));
    gco::set_quaternion(d.orientations, i, q);
  }
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s <robot.urdf>\n", argv[0]);
    return 2;
  }
  try {
    const gco::Robot robot = gco::Robot::from_urdf_file(argv[1]);
    const std::vector<gco::Demonstration> demos = {demonstration(0.06, 0.0, 900), demonstration(0.0, 0.06, 1100),
                                                   demonstration(-0.06, 0.0, 1000), demonstration(0.0, -0.06, 950)};
    gco::PreprocessOptions pre;
    pre.samples = 1500;
    const gco::Preprocessed learnt = gco::preprocess(demos, pre);

    gco::Scene scene;
    gco::OrientedBox duct;
    duct.name = "duct";
    duct.size = Eigen::Vector3d(0.4, 0.4, 0.2);
    duct.pose.position = Eigen::Vector3d(1.9, 0.0, 2.3);
    scene.add_obstacle(duct);
    gco::OrientedBox tile;
    tile.name = "tile";
    tile.size = Eigen::Vector3d(0.3, 0.3, 0.015);
    tile.pose.position = Eigen::Vector3d(0, 0, 0.0075);
    scene.set_carried(tile);
    scene.set_robot(robot);

    gco::PlannerOptions options;
    options.method = gco::Method::GCO;
    options.critical.policy = gco::CriticalPolicy::NearPlane;
    options.critical.plane_point = Eigen::Vector3d(0, 0, 2.2);
    options.critical.component_half_diagonal = 0.21;
    gco::Pose start;
    start.position = Eigen::Vector3d(1.32, 0.01, 1.7);
    gco::Pose target;
    target.position = Eigen::Vector3d(1.3, 0.0, 2.2);

    const gco::Planner planner(robot, scene);
    const gco::Plan plan = planner.plan(learnt.aligned, start, target, options);
    std::printf("plan: %s, %zu waypoints, insertion at %ld, %zu critical orientations, eta %.3f\n",
                gco::to_string(plan.status), plan.poses.size(), static_cast<long>(plan.insertion),
                plan.critical_indices.size(), plan.similarity_ratio);
    std::printf("times (ms): encode %.2f, reproduce %.2f, orientation %.2f, IK %.2f, validation %.2f\n",
                plan.times.encode_ms, plan.times.reproduce_ms, plan.times.orientation_ms,
                plan.times.ik_ms, plan.times.validation_ms);
    return plan.status == gco::PlanStatus::Ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
