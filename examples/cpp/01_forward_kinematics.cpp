// 01_forward_kinematics: load a URDF arm, print the tool pose at the nominal configuration,
// solve IK back to it from another seed, and check the answer. Exit code 0 only on success.
//   usage: 01_forward_kinematics <robot.urdf> [base_link] [tip_link]
#include <gco/gco.hpp>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s <robot.urdf> [base_link] [tip_link]\n", argv[0]);
    return 2;
  }
  try {
    const gco::Robot robot = gco::Robot::from_urdf_file(argv[1], argc > 2 ? argv[2] : "base_link",
                                                        argc > 3 ? argv[3] : "tcp");
    std::printf("%s: %d joints, %s -> %s\n", robot.name().c_str(), robot.dof(),
                robot.base_link().c_str(), robot.tip_link().c_str());

    const Eigen::VectorXd q = robot.nominal_configuration();
    const gco::Pose tool = robot.forward_kinematics(q);
    std::printf("nominal q (rad):");
    for (int i = 0; i < q.size(); ++i) std::printf(" %.4f", q(i));
    std::printf("\ntip position (m): %.4f %.4f %.4f\n", tool.position.x(), tool.position.y(),
                tool.position.z());
    std::printf("tip orientation (x y z w): %.4f %.4f %.4f %.4f\n", tool.orientation.x(),
                tool.orientation.y(), tool.orientation.z(), tool.orientation.w());

    // IK back to that pose from a seed 0.3 rad away on every joint (clamped into limits).
    const Eigen::VectorXd seed = (q.array() + 0.3).matrix();
    const gco::IkResult ik = robot.inverse_kinematics(tool, seed);
    std::printf("IK: %s after %d iterations, position error %.2e m, orientation error %.2e rad\n",
                gco::to_string(ik.status), ik.iterations, ik.position_error,
                ik.orientation_error);
    if (!ik.ok()) return 1;
    const gco::Pose back = robot.forward_kinematics(ik.q);
    if ((back.position - tool.position).norm() > 1e-6) {
      std::fprintf(stderr, "IK answer does not reach the pose\n");
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
