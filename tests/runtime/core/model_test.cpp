// core/model: the thin layer over a model's function table.
#include <catch2/catch.hpp>

#include <random>

#include "core/model.hpp"
#include "core/registry.hpp"

using namespace robomill;

// Reference: outputs(), the full tool-frame entry (poses, velocities, Jacobians), against the pose
// that compute_output_poses takes from frames(): two generated paths to the same frame.
TEST_CASE("output poses from the frames equal those of outputs() on every shipped model", "[model]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-1.5, 1.5), small(-1e-3, 1e-3);
  int with_frames = 0;
  for (const std::string& name : shipped_model_names()) {
    INFO(name);
    const Model model = load_model(name);
    if (model.nout == 0) continue;
    Data poses(model), full(model);
    with_frames += !model.output_frames.empty();
    for (int trial = 0; trial < 20; ++trial) {
      Eigen::VectorXd q = model.initial_q, qd = Eigen::VectorXd::Zero(model.nq);
      for (int i = 0; i < model.nq; ++i) {
        q[i] += model.coordinate_names[i].rfind("q", 0) == 0 && i < 6 ? angle(rng) : small(rng);
        qd[i] = small(rng);
      }
      const double t = 0.01 * trial;
      compute_outputs(model, full, t, q, qd);
      compute_output_poses(model, poses, t, q, qd);
      const double scale = 1 + full.output_position.cwiseAbs().maxCoeff();
      CHECK((poses.output_position - full.output_position).cwiseAbs().maxCoeff() <= 1e-13 * scale);
      CHECK((poses.output_rotation - full.output_rotation).cwiseAbs().maxCoeff() <= 1e-13);
    }
  }
  CHECK(with_frames > 0);  // the frames path was taken, not only the fallback
}

// Reference: the same model without its forward_dynamics entry, where compute_forward_dynamics
// falls back to compute_dynamics and Eigen's pivoting LDLT in the Data (a second method for qdd).
TEST_CASE("compute_forward_dynamics: the generated entry and the fallback give the same qdd", "[model]") {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), rate(-2.0, 2.0), input(-5.0, 5.0);
  for (const std::string& name : {"pendulum", "double_pendulum", "planar3r_rigid", "m20ia_rigid", "kr500_rigid"}) {
    INFO(name);
    const Model model = load_model(name);
    REQUIRE(model.functions.forward_dynamics != nullptr);
    Model without = model;
    without.functions.forward_dynamics = nullptr;
    Data a(model), b(without);
    double worst = 0;
    for (int trial = 0; trial < 50; ++trial) {
      Eigen::VectorXd q(model.nq), qd(model.nq), u(model.nu);
      for (int i = 0; i < model.nq; ++i) q[i] = angle(rng), qd[i] = rate(rng);
      for (int i = 0; i < model.nu; ++i) u[i] = input(rng);
      CHECK_FALSE(compute_forward_dynamics(model, a, 0.1, q, qd, u));
      CHECK(compute_forward_dynamics(without, b, 0.1, q, qd, u));  // M computed and factorized
      CHECK((b.mass_matrix * b.acceleration - b.forces).norm() <= 1e-12 * (b.forces.norm() + 1.0));
      worst = std::max(worst, (a.acceleration - b.acceleration).norm() / b.acceleration.norm());
    }
    CHECK(worst < 1e-11);
  }
}
