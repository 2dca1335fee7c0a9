// The predicted mean cutting force (control/predicted_force.hpp) against Altintas' closed-form mean
// forces, through a box's face and in a path's own cut.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

#include "control/predicted_force.hpp"
#include "core/error.hpp"
#include "test_support.hpp"

using namespace robomill;
using Eigen::Vector3d;

namespace {
// Altintas, Manufacturing Automation (2nd ed., 2012), eqs. 2.31-2.33: the mean forces per tooth
// period of a straight end mill between the entry and exit angles (phi from the normal y axis,
// clockwise; the feed along +x), the edge coefficients per unit axial depth.
Vector3d altintas_mean_force(const milling::CuttingLaw& K, int N, double a, double c, double phi_st, double phi_ex) {
  auto Fx = [&](double p) {
    return N * a * c / (8 * M_PI) * (K.Ktc * std::cos(2 * p) - K.Krc * (2 * p - std::sin(2 * p))) +
           N * a / (2 * M_PI) * (-K.Kte * std::sin(p) + K.Kre * std::cos(p));
  };
  auto Fy = [&](double p) {
    return N * a * c / (8 * M_PI) * (K.Ktc * (2 * p - std::sin(2 * p)) + K.Krc * std::cos(2 * p)) -
           N * a / (2 * M_PI) * (K.Kte * std::cos(p) + K.Kre * std::sin(p));
  };
  auto Fz = [&](double p) { return N * a / (2 * M_PI) * (-K.Kac * c * std::cos(p) + K.Kae * p); };
  return Vector3d(Fx(phi_ex) - Fx(phi_st), Fy(phi_ex) - Fy(phi_st), Fz(phi_ex) - Fz(phi_st));
}

control::CutPrediction al7075_cut(milling::Rotation rotation, int teeth) {
  control::CutPrediction cut;
  // Altintas' Al 7075-T6 coefficients (as cases/robot6/pocket_al7075.toml)
  cut.law.Ktc = 796e6, cut.law.Krc = 168.8e6, cut.law.Kac = 222e6;
  cut.law.Kte = 27.7e3, cut.law.Kre = 30.8e3, cut.law.Kae = 1.8e3;
  cut.radius = 0.005;
  cut.teeth = teeth;
  cut.rotation = rotation;
  cut.spindle_speed = 6000 * M_PI / 30;
  cut.box = Vector3d(0.06, 0.04, 0.02);
  return cut;
}

void check_close(const Vector3d& got, const Vector3d& want, double rel) {
  for (int i = 0; i < 3; ++i) {
    INFO("component " << i << ": got " << got[i] << " want " << want[i]);
    CHECK(std::abs(got[i] - want[i]) <= rel * want.norm());
  }
}
}  // namespace

TEST_CASE("the predicted mean force of a straight cut equals Altintas' closed form", "[control][predicted_force]") {
  // Reference: Altintas' closed-form mean forces (above). The material on the right of the feed
  // (the band s = R cos(phi) from -R to -R + b): a clockwise tool is his down-milling frame as it
  // is, a counter-clockwise one the mirror image (y -> -y) of his up-milling. Within 1e-4: the law's
  // edge force ramps in over the first 1 um of chip (forces.hpp), which moves the mean by
  // O((1 um / c)^2) where a tooth enters or leaves at zero chip.
  const double R = 0.005, a = 1e-3, c = 5e-5;
  for (int teeth : {2, 3}) {
    for (double b : {2 * R, R, 0.3 * R}) {  // radial depth: slot, half, light
      const double ad = b / (2 * R);
      const control::CutPrediction cw = al7075_cut(milling::Rotation::clockwise, teeth);
      check_close(control::mean_force_in_band(cw, c, a, -R, -R + b),
                  altintas_mean_force(cw.law, teeth, a, c, std::acos(2 * ad - 1), M_PI), 1e-4);
      const control::CutPrediction ccw = al7075_cut(milling::Rotation::counter_clockwise, teeth);
      Vector3d want = altintas_mean_force(ccw.law, teeth, a, c, 0, std::acos(1 - 2 * ad));
      want.y() = -want.y();
      check_close(control::mean_force_in_band(ccw, c, a, -R, -R + b), want, 1e-4);
    }
  }
  // the slot of cases/robot6/pocket_al7075.toml (0.05 mm per tooth): the book's Fx = -N a c Krc/4 -
  // N a Kre/pi, Fy = N a c Ktc/4 + N a Kte/pi, Fz = N a c Kac/pi + N a Kae/2
  const control::CutPrediction cut = al7075_cut(milling::Rotation::clockwise, 3);
  const Vector3d slot = control::mean_force_in_band(cut, c, a, -R, R);
  CHECK(slot.x() == Approx(-3 * a * c * 168.8e6 / 4 - 3 * a * 30.8e3 / M_PI).epsilon(1e-4));
  CHECK(slot.y() == Approx(3 * a * c * 796e6 / 4 + 3 * a * 27.7e3 / M_PI).epsilon(1e-4));
  CHECK(slot.z() == Approx(3 * a * c * 222e6 / M_PI + 3 * a * 1.8e3 / 2).epsilon(1e-4));
  // the helix lengthens the edge when the edge coefficients are per edge length
  control::CutPrediction helical = cut;
  helical.helix_angle = M_PI / 6;
  helical.law.edge_per = milling::EdgeMeasure::edge_length;
  milling::CuttingLaw edge = cut.law;
  edge.Kte /= std::cos(M_PI / 6), edge.Kre /= std::cos(M_PI / 6), edge.Kae /= std::cos(M_PI / 6);
  check_close(control::mean_force_in_band(helical, c, a, -R, R), altintas_mean_force(edge, 3, a, c, 0, M_PI), 1e-4);
}

TEST_CASE("the predicted force follows the nominal path into a box, through its own cut and back out",
          "[control][predicted_force]") {
  // References: Altintas' closed form for the engaged angles the geometry gives. A G-code slot 1 mm
  // deep along +x into the box [0, 60] x [-40, 0] x [-20, 0] mm from its left face, 3 teeth at
  // 6000 rpm and 15 mm/s (0.05 mm per tooth), then back along itself, inside its own cut.
  const std::filesystem::path dir = test::scratch_dir("predicted_force");
  std::ofstream(dir / "slot.nc") << "G21 G90 G17\nS6000 M3\nG1 X20 Y-20 Z-1 F900\nG1 X10 Y-20\nM30\n";
  const Vector3d origin(1.0, 0.2, 0.5);  // the workpiece frame in ground (a translation)
  control::LineTrajectory trajectory;
  trajectory.frame_origin = origin;
  trajectory.toolpath = std::make_shared<const control::Toolpath>(
      control::Toolpath::read((dir / "slot.nc").string(), Vector3d(-0.010, -0.020, -0.001), control::ToolpathLimits{}));
  control::CutPrediction cut = al7075_cut(milling::Rotation::clockwise, 3);
  cut.workpiece_origin = origin;
  const control::PredictedCuttingForce predicted(cut, trajectory);
  const double R = 0.005, a = 1e-3, c = 5e-5, v = 0.015, ramp = v / 0.5;  // the 0.5 m/s^2 trapezoid
  auto at_x = [&](double x) { return ramp + (x + 0.010 - 0.5 * v * ramp) / v; };  // s, on the first move
  // 10 mm before the face: nothing; the centre R/2 before it: the front tips with x >= 0,
  // |alpha| <= 60 deg, phi from 30 to 150 deg
  CHECK(predicted.force(at_x(-0.009)).norm() == 0);
  const control::PredictedCuttingForce::Engagement e = predicted.engagement(at_x(-R / 2));
  CHECK(e.feed_per_tooth == Approx(c).epsilon(1e-6));
  CHECK(e.depth == Approx(a).epsilon(1e-9));
  CHECK(e.tip.x() == Approx(-R / 2).margin(1e-9));
  check_close(predicted.force(at_x(-R / 2)), altintas_mean_force(cut.law, 3, a, c, M_PI / 6, 5 * M_PI / 6), 1e-4);
  // inside: the full slot (phi 0 to pi)
  const Vector3d slot = altintas_mean_force(cut.law, 3, a, c, 0, M_PI);
  check_close(predicted.force(at_x(0.010)), slot, 1e-4);
  // on the way back (5 mm from its start at X20): the front half is in the slot it cut, no force;
  // the feed turned, so a force would point the other way
  const control::ToolpathSegment& back = trajectory.toolpath->segments()[1];
  const double t_back = back.start_time + ramp + (0.005 - 0.5 * v * ramp) / v;
  CHECK(predicted.engagement(t_back).tip.x() == Approx(0.015).margin(1e-9));
  CHECK(predicted.engagement(t_back).feed.x() == Approx(-1));
  CHECK(predicted.force(t_back).norm() < 1e-6 * slot.norm());  // (the tips at 90 deg graze the wall)
  // at an exact stop the feed is zero: no chip, no force (the edge force's ramp; the central
  // difference of the speed there sees 1e-6 s of the acceleration)
  CHECK(predicted.force(back.start_time).norm() < 1e-5 * slot.norm());
  std::filesystem::remove_all(dir);
}

TEST_CASE("the predicted force refuses a cut it cannot represent", "[control][predicted_force]") {
  // Reference: the rules on bad input (a tool without teeth; a workpiece without a box).
  control::LineTrajectory line;
  control::CutPrediction cut = al7075_cut(milling::Rotation::clockwise, 3);
  cut.teeth = 0;
  CHECK_THROWS_AS(control::PredictedCuttingForce(cut, line), UserError);
  cut = al7075_cut(milling::Rotation::clockwise, 3);
  cut.box = Vector3d::Zero();
  CHECK_THROWS_WITH(control::PredictedCuttingForce(cut, line), Catch::Contains("needs a box workpiece"));
}
