// solve_tip_force (milling/tip_compliance.hpp) on force laws whose tip and force are known in
// closed form: a linear law (the linear solve), and a force that jumps across a plane (Filippov's
// sliding solution: the tip on the plane, the force between the two sides').
#include "milling/tip_compliance.hpp"

#include <catch2/catch.hpp>

using namespace robomill::milling;

namespace {
// F = K (c0 - c): a linear spring-like law (N), its Jacobian -K.
struct Linear : TipForce {
  Eigen::Matrix3d K;
  Eigen::Vector3d c0;
  Eigen::Vector3d at(const Eigen::Vector3d& c) override {
    jacobian = -K;
    return K * (c0 - c);
  }
};
// F = low for c.x < 0, low + jump beyond: a force switching on across the plane x = 0.
struct Switch : TipForce {
  Eigen::Vector3d low, jump;
  Eigen::Vector3d at(const Eigen::Vector3d& c) override { return c.x() < 0 ? low : Eigen::Vector3d(low + jump); }
};
}  // namespace

TEST_CASE("the tip and its force solve F = force(base + S F)", "[milling][tip_compliance]") {
  const Eigen::Matrix3d S = (Eigen::Matrix3d() << 3e-9, 1e-10, 0, 1e-10, 2e-9, 0, 0, 0, 1e-9).finished();  // m/N
  const Eigen::Vector3d base(0.01, -0.002, -0.001);
  SECTION("a linear law: the linear solve") {
    // Reference: F = K (c0 - base - S F), so (I + K S) F = K (c0 - base).
    Linear f;
    f.K << 2e6, 3e5, 0, -4e5, 1e6, 0, 0, 0, 5e5;  // N/m, cutting-stiffness sized
    f.c0 = base + Eigen::Vector3d(5e-5, 2e-5, 1e-5);
    Eigen::Vector3d tip;
    const Eigen::Vector3d F = solve_tip_force(base, S, Eigen::Vector3d::Zero(), f, tip);
    const Eigen::Vector3d expected = (Eigen::Matrix3d::Identity() + f.K * S).partialPivLu().solve(f.K * (f.c0 - base));
    CHECK((F - expected).norm() <= 1e-12 * expected.norm());
    CHECK((tip - (base + S * F)).norm() <= 1e-18);
  }
  SECTION("a force that jumps across the tip's plane: the tip stays on it") {
    // Reference: Filippov. The force switches on (a tooth's edge force) when the tip passes x = 0
    // and pushes it back: at the low force the tip is 0.1 um beyond the switch, at the high one
    // 0.14 um before it, so no F has F = force(tip(F)); the solution holds the tip on x = 0 with
    // low + l jump, l = (0 - base.x - (S low).x) / (S jump).x.
    Switch f;
    f.low = Eigen::Vector3d(-20, 5, 0);
    f.jump = Eigen::Vector3d(-80, 10, 0);
    const Eigen::Vector3d b(1e-7 - (S * f.low).x(), 0, 0);  // the tip at the low force 0.1 um beyond x = 0
    Eigen::Vector3d tip;
    const Eigen::Vector3d F = solve_tip_force(b, S, Eigen::Vector3d::Zero(), f, tip);
    const double l = (0 - b.x() - (S * f.low).x()) / (S * f.jump).x();
    REQUIRE(l > 0);
    REQUIRE(l < 1);
    CHECK((F - (f.low + l * f.jump)).norm() <= 1e-6 * f.jump.norm());
    CHECK(std::abs(tip.x()) <= 1e-14);
  }
  SECTION("a force that jumps where the tip does not reach: the side it is on") {
    Switch f;
    f.low = Eigen::Vector3d(-20, 5, 0);
    f.jump = Eigen::Vector3d(-80, 10, 0);
    Eigen::Vector3d tip;
    const Eigen::Vector3d F = solve_tip_force(Eigen::Vector3d(-1e-5, 0, 0), S, Eigen::Vector3d::Zero(), f, tip);
    CHECK(F == f.low);
  }
}
