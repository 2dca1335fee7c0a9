#include <catch2/catch.hpp>
#include <cmath>

#include "milling/frf_file.hpp"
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

TEST_CASE("ZOA: modes with 3-D directions along x and y give the x, y lists' lobes exactly", "[milling][zoa][modes]") {
  // Reference: the x, y lists (the receptance d d^T h with d = e_x or e_y is diag(h_x, h_y)).
  StabilityProblem lists;
  lists.teeth = 3, lists.Kt = 7e8, lists.Kn = 2e8;
  immersion_angles(0.004, 0.01, false, lists.phi_start, lists.phi_exit);
  lists.modes.x = {mode_from_mass(922, 0.011, 0.03993), mode_from_modal(2100, 0.03, 6e7)};
  lists.modes.y = {mode_from_modal(1300, 0.02, 3e7)};
  StabilityProblem directed = lists;
  directed.modes.x.clear(), directed.modes.y.clear();
  directed.modes.directed = {{lists.modes.x[0], Eigen::Vector3d::UnitX()},
                             {lists.modes.x[1], Eigen::Vector3d::UnitX()},
                             {lists.modes.y[0], Eigen::Vector3d::UnitY()}};
  std::vector<double> speeds;
  for (int i = 0; i <= 200; ++i) speeds.push_back((4000 + 100.0 * i) * 2 * M_PI / 60);
  CHECK(zoa_critical_depth(directed, speeds) == zoa_critical_depth(lists, speeds));
}

TEST_CASE("ZOA on a sampled FRF equals ZOA on the modes it was sampled from", "[milling][zoa][modes]") {
  // Reference: ZOA on the modal set itself. The FRF is its receptance on a 0.5 Hz grid (no noise),
  // interpolated linearly: the half-power bands are 20 Hz and more, so the interpolation's error is
  // of order (0.5 / 20)^2 / 8, below 1e-4, and the depths agree to 0.5 %.
  StabilityProblem p;
  p.teeth = 2, p.Kt = 7.96e8, p.Kn = 1.68e8;
  immersion_angles(0.005, 0.02, false, p.phi_start, p.phi_exit);
  p.modes.directed = {{mode_from_modal(700, 0.015, 2e7), Eigen::Vector3d(0.8, 0.5, 0.33).normalized()},
                      {mode_from_modal(760, 0.02, 3e7), Eigen::Vector3d(-0.4, 0.9, 0.2).normalized()},
                      {mode_from_modal(1800, 0.02, 8e7), Eigen::Vector3d(0.5, 0.5, 0.7).normalized()}};
  const double lo = 0.5 * 700, hi = 3 * 1800;  // the band the modal ZOA scans
  MeasuredFrf frf;
  frf.file = "sampled";
  for (double f = lo; f <= hi + 1e-9; f += 0.5) {
    frf.frequency_hz.push_back(f);
    frf.H.push_back(p.modes.receptance(2 * M_PI * f));
  }
  std::vector<double> speeds;
  for (int i = 0; i <= 120; ++i) speeds.push_back((3000 + 100.0 * i) * 2 * M_PI / 60);
  const auto modal = zoa_critical_depth(p, speeds);
  const auto measured = zoa_critical_depth(p, speeds, 2 * M_PI * frf.frequency_hz.front(), 2 * M_PI * frf.frequency_hz.back(),
                                           [&](double w) { return in_plane_receptance(frf, w); });
  for (size_t i = 0; i < speeds.size(); ++i) {
    INFO(speeds[i] * 30 / M_PI << " rpm");
    CHECK(measured[i] == Approx(modal[i]).epsilon(0.005));
  }
}
