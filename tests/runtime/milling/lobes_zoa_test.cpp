#include <catch2/catch.hpp>
#include <cmath>

#include "milling/lobes.hpp"

using namespace robomill::milling;

TEST_CASE("mean directional factors match Altintas & Budak's slotting values", "[milling][zoa]") {
  // Reference: Altintas & Budak 1995 closed form; in a slot (0..pi) alpha_xx = alpha_yy = -pi Kr,
  // alpha_xy = -pi, alpha_yx = pi.
  StabilityProblem p;
  p.Kt = 6e8, p.Kn = 2e8, p.phi_start = 0, p.phi_exit = M_PI;
  Eigen::Matrix2d a = mean_directional_factors(p);
  CHECK(a(0, 0) == Approx(-M_PI / 3));
  CHECK(a(1, 1) == Approx(-M_PI / 3));
  CHECK(a(0, 1) == Approx(-M_PI));
  CHECK(a(1, 0) == Approx(M_PI));
}

TEST_CASE("ZOA of the 1-DOF slot benchmark sits on its closed-form flat limit", "[milling][zoa]") {
  // Reference: closed form. Mean directional factor h = N Kn / 4 and min Re G = -1/(4 k zeta (1 +
  // zeta)), so a_lim = 1 / (2 h |Re G|min) = 8 k zeta (1 + zeta) / (N Kn) = 0.298 mm.
  StabilityProblem p;
  p.teeth = 2, p.Kt = 6e8, p.Kn = 2e8, p.phi_start = 0, p.phi_exit = M_PI;
  Mode m = mode_from_mass(922, 0.011, 0.03993);
  p.modes.x.push_back(m);
  const double closed = 8 * m.stiffness * 0.011 * 1.011 / (2 * 2e8);
  CHECK(closed == Approx(0.298e-3).epsilon(0.002));
  std::vector<double> speeds;
  for (int i = 0; i <= 4000; ++i) speeds.push_back((5000 + 5.0 * i) * 2 * M_PI / 60);
  auto a = zoa_critical_depth(p, speeds);
  // every local minimum (lobe bottom) is the flat limit
  int bottoms = 0;
  for (size_t i = 1; i + 1 < a.size(); ++i)
    if (a[i] <= a[i - 1] && a[i] <= a[i + 1] && a[i] < 2 * closed) {
      ++bottoms;
      CHECK(a[i] == Approx(closed).epsilon(0.002));
    }
  CHECK(bottoms >= 4);  // the lobes k = 1..4 between 5000 and 25000 rpm
  for (double v : a) CHECK(v >= closed * (1 - 1e-6));
}

TEST_CASE("ZOA of a symmetric 2-DOF tool agrees with SDM in slotting", "[milling][zoa]") {
  // Reference: a second method, SDM; for slotting the ZOA is known to be accurate (Altintas &
  // Budak 1995; Insperger et al. 2003), here within 3 % away from lobe crossings.
  StabilityProblem p;
  p.teeth = 2, p.Kt = 6e8, p.Kn = 2e8, p.phi_start = 0, p.phi_exit = M_PI;
  p.modes.x.push_back(mode_from_mass(922, 0.011, 0.03993));
  p.modes.y.push_back(mode_from_mass(922, 0.011, 0.03993));
  SdmWorkspace ws(p, {});
  for (double rpm : {7400.0, 10100.0, 15900.0}) {
    // take the minimum in a window around the lobe bottom for both methods
    double zoa = 1, sdm = 1;
    for (int i = -6; i <= 6; ++i) {
      double s = rpm * (1 + 0.01 * i) * 2 * M_PI / 60;
      zoa = std::min(zoa, zoa_critical_depth(p, {s})[0]);
      ws.set_speed(s);
      sdm = std::min(sdm, sdm_critical_depth(ws, 2e-3, 1e-7));
    }
    INFO("near " << rpm << " rpm: ZOA " << zoa << " SDM " << sdm);
    CHECK(zoa == Approx(sdm).epsilon(0.05));
  }
}
