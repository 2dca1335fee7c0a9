#include "control/joint_controller.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <unistd.h>

#include "core/registry.hpp"
#include "test_support.hpp"
#include "integrators/cvode.hpp"
#include "integrators/generalized_alpha.hpp"

using namespace robomill;
using namespace robomill::control;

namespace {
// The seed's Appendix C controller on three_dc_motors, with a set point that does not move.
JointControllerSettings motor_controller(const Model& model, const Eigen::Vector3d& target) {
  JointControllerSettings s;
  s.joints = {0, 1, 2};
  s.inputs = {model.input_index("U0"), model.input_index("U1"), model.input_index("U2")};
  s.gains = {PidGains{19.62, 0.79, 36.57, 4.39, 0}, PidGains{5.45, 0.13, 17.37, 2.56, 0},
             PidGains{2.18, 1.29, 0.28, 64.52, 0}};
  s.ik = IkMethod::planar3r;
  s.arm = Planar3R{1.0, 0.68, 0.15};
  s.sample_rate = 100;
  s.start_time = 0.05;
  const Eigen::Vector3d pose = forward_kinematics(s.arm, target);
  s.trajectory.start = Eigen::Vector3d(pose[0], pose[1], 0);
  s.trajectory.rotation = Eigen::AngleAxisd(pose[2], Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.planar_angle = pose[2];
  s.elbow = 1;
  return s;
}

// Advances `simulate(t)` to each sample time and compares the joints with the exact sampled-data
// solution of the plants J q'' = (Km/Ra)(U - Kb q'): with U held over a sample the update is
// closed form (Franklin, Powell & Workman, Digital Control, ch. 4). Returns the largest gap.
template <class Simulate>
double gap_to_zero_order_hold(const Model& model, const JointControllerSettings& s,
                              const Eigen::Vector3d& target, double t_end, Simulate simulate) {
  const double Km = 0.77, Kb = 0.77, Ra = 0.17;
  const double J[3] = {205.977, 35.8189, 0.139508};
  const double hs = 1 / s.sample_rate;
  Eigen::Vector3d theta = model.initial_q.head<3>(), omega = Eigen::Vector3d::Zero();
  std::array<PidState, 3> pid{};
  double worst = 0;
  for (int k = 0; s.start_time + k * hs < t_end - 1e-9; ++k) {
    const double tk = s.start_time + k * hs;
    const Eigen::VectorXd q = simulate(tk);
    for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(q[i] - theta[i]));
    for (int i = 0; i < 3; ++i) {
      const double U = pid_update(s.gains[i], pid[i], target[i] - theta[i], hs);
      const double tau = J[i] * Ra / (Km * Kb), G = Km / (Ra * J[i]), e = std::exp(-hs / tau);
      theta[i] += omega[i] * tau * (1 - e) + G * tau * (hs - tau * (1 - e)) * U;
      omega[i] = omega[i] * e + G * tau * (1 - e) * U;
    }
  }
  return worst;
}

Model motor_model() {
  static const std::string cache = robomill::test::scratch_dir("controller_cache").string();
  ::setenv("ROBOMILL_CACHE", cache.c_str(), 1);
  return load_model(std::string(ROBOMILL_SOURCE_DIR) + "/cases/validation/three_dc_motors.toml");
}
}  // namespace

TEST_CASE("sampled PID on DC motors matches the exact zero-order-hold solution",
          "[control][controller]") {
  // Reference: the exact sampled-data solution (gap_to_zero_order_hold). The controller and the
  // integrator (trapezoidal, 100 steps per sample) must reproduce it: samples at t0 + k/f only,
  // outputs held in between, the set point from the inverse kinematics.
  const Model model = motor_model();
  const Eigen::Vector3d target(0.3, 0.5, -0.4);
  const JointControllerSettings s = motor_controller(model, target);
  JointController controller(model, s);
  GeneralizedAlphaSettings gs;
  gs.step = 1e-4;
  GeneralizedAlpha integrator(model, gs);
  integrator.initialize(0, model.initial_q, model.initial_qd, Eigen::VectorXd::Zero(3), &controller);
  const double worst = gap_to_zero_order_hold(model, s, target, 12.0, [&](double tk) {
    while (integrator.time() < tk - 1e-12) integrator.step(tk);
    REQUIRE(integrator.time() == Approx(tk).margin(1e-12));
    return integrator.q();
  });
  CHECK(controller.samples() == 1195);  // t0 + k/f for k = 0..1194, all before t_end
  CHECK(worst < 1e-6);
  // the fast joint has settled on its set point (the Appendix C gains overshoot it by 0.1 rad at
  // 1.8 s); the base joint, with its 59 s time constant, is still on its way
  CHECK(integrator.q()[2] == Approx(target[2]).margin(1e-4));
}

TEST_CASE("CVODE stops on every controller sample and restarts there", "[control][controller]") {
  // Reference: the same exact sampled-data solution; output times (every 0.025 s) that are not
  // sample times must not delay a sample.
  const Model model = motor_model();
  const Eigen::Vector3d target(0.3, 0.5, -0.4);
  const JointControllerSettings s = motor_controller(model, target);
  JointController controller(model, s);
  Cvode integrator(model, CvodeSettings{1e-9, 1e-11, 100000});
  integrator.initialize(0, model.initial_q, model.initial_qd, Eigen::VectorXd::Zero(3), &controller);
  double t_row = 0;
  const double worst = gap_to_zero_order_hold(model, s, target, 3.0, [&](double tk) {
    while (t_row + 0.025 < tk + 1e-12) integrator.advance(t_row += 0.025);  // rows on the way
    integrator.advance(tk);
    return integrator.q();
  });
  CHECK(worst < 1e-7);
  std::filesystem::remove_all(std::filesystem::path(std::getenv("ROBOMILL_CACHE")));
}
