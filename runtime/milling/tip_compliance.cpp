#include "milling/tip_compliance.hpp"

#include <cmath>

namespace robomill::milling {

Eigen::Vector3d solve_tip_force(const Eigen::Vector3d& base, const Eigen::Matrix3d& S, const Eigen::Vector3d& guess,
                                TipForce& force, Eigen::Vector3d& centre) {
  // A residual at the force's round-off, or one that moves the tip by less than the round-off of
  // its coordinates (the force's noise from a tool point a metre from the base: 1e-9 N at the
  // KR500's 2e6 N/m of cutting stiffness), is the solution.
  const double tip_round_off = 1e-15 + 1e-13 * base.norm();  // m
  const auto converged = [&](const Eigen::Vector3d& r, const Eigen::Vector3d& F) {
    return r.norm() <= 1e-12 * (F.norm() + 1.0) || (S * r).norm() <= tip_round_off;  // N: a pN floor at no force
  };
  Eigen::Vector3d F = guess;
  for (int i = 0; i < 20; ++i) {
    centre = base + S * F;
    const Eigen::Vector3d at_tip = force.at(centre);
    const Eigen::Vector3d r = F - at_tip;
    if (converged(r, at_tip)) return at_tip;
    const Eigen::Matrix3d J = Eigen::Matrix3d::Identity() - force.jacobian * S;
    F -= J.partialPivLu().solve(r);
  }
  // the switch between F (side a) and the force its tip gets (side b): where along the segment
  // the force at the tip turns from pulling towards b to pulling back towards a
  const Eigen::Vector3d Fa = F;
  centre = base + S * Fa;
  const Eigen::Vector3d jump = force.at(centre) - Fa;
  const auto pull = [&](double l) {
    centre = base + S * (Fa + l * jump);
    return (force.at(centre) - (Fa + l * jump)).dot(jump);
  };
  if (!(pull(1) < 0)) return Eigen::Vector3d::Constant(std::nan(""));
  const double span = (S * jump).norm();  // m, the tip's travel across the segment
  double lo = 0, hi = 1;
  while ((hi - lo) * span > 1e-15 && hi - lo > 1e-15)  // m: the tip on the switch to round-off
    (pull(0.5 * (lo + hi)) > 0 ? lo : hi) = 0.5 * (lo + hi);
  centre = base + S * (Fa + hi * jump);
  force.at(centre);  // the workspace at the tip
  return Fa + hi * jump;
}

}  // namespace robomill::milling
