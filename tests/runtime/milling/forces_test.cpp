#include "milling/forces.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "core/error.hpp"
#include "milling/surface.hpp"

using namespace robomill::milling;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// A rigid tool moving along +x at height yc over the paper's workpiece (below y = 0), the slot
// already cut up to x0 so that the cut is steady after one revolution. Returns the mean force over
// the last revolution and, through `chip`, the chip thickness of tooth 0 against the Altintas
// immersion angle (clockwise from +y) over that revolution.
struct RigidCut {
  Tool tool;
  CuttingLaw law;
  double feed = 1e-5;           // m per tooth
  double yc = 0;                // tool centre height
  int steps_per_revolution = 1440;
  int revolutions = 3;
  std::vector<std::pair<double, double>> chip;  // (phi, h) of tooth 0, last revolution
  std::unique_ptr<Surface> surface;

  Vector3d run() {
    const double R = tool.radius, x0 = 0.02;
    surface = std::make_unique<Surface>(Surface::rectangle(0.08, 0.03), tool.discs, R / 4);
    EraseWorkspace ews;
    // pre-cut: the region swept by the tool coming from the left up to x0
    std::vector<Vector2d> pts, hull;
    for (int i = 0; i < 720; ++i) {
      double a = 2 * M_PI * i / 720;
      pts.push_back(Vector2d(x0, yc) + R * Vector2d(std::cos(a), std::sin(a)));
      pts.push_back(Vector2d(-0.01, yc) + R * Vector2d(std::cos(a), std::sin(a)));
    }
    convex_hull(pts, hull);
    for (int k = 0; k < tool.discs; ++k) surface->erase(k, hull, ews);
    ForceWorkspace ws(tool);
    const double dtheta = 2 * M_PI / steps_per_revolution;
    const double dx = feed * tool.teeth / steps_per_revolution;
    Vector2d c_prev(x0 - 0.5 * dx, yc);
    double th_prev = -0.5 * dtheta;
    Vector3d mean = Vector3d::Zero();
    for (int i = 1; i <= steps_per_revolution * revolutions; ++i) {
      // samples mid-way between the angles where teeth enter and leave (multiples of dtheta)
      double th = (i - 0.5) * dtheta;
      Vector2d c(x0 + (i - 0.5) * dx, yc);
      Vector3d F = cutting_force(tool, law, *surface, th, Vector3d(c.x(), c.y(), 0), ws);
      if (i > steps_per_revolution * (revolutions - 1)) {
        mean += F / steps_per_revolution;
        double psi = tooth_direction(tool, 0, 0, th);
        chip.emplace_back(std::remainder(M_PI / 2 - psi, 2 * M_PI), ws.chip_thickness(0, 0));
      }
      erase_swept(tool, *surface, th_prev, c_prev, th, c, dtheta, 0.2 * dtheta, ews);
      th_prev = th, c_prev = c;
    }
    return mean;
  }
};

// Altintas, Manufacturing Automation (2nd ed.), average forces per tooth period of a straight end
// mill (Eq. 2.x): integrals of Fx = -Ft cos(phi) - Fr sin(phi), Fy = Ft sin(phi) - Fr cos(phi),
// Fz = Fa with Ft = Ktc a c sin(phi) + Kte a, ... between the entry and exit angles.
Vector3d altintas_mean_force(const CuttingLaw& K, int N, double a, double c, double phi_st,
                             double phi_ex) {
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

CuttingLaw test_law() {
  CuttingLaw law;
  law.Ktc = 6e8, law.Krc = 2e8, law.Kac = 1e8;
  law.Kte = 2e4, law.Kre = 1e4, law.Kae = 5e3;
  return law;
}

void check_close(const Vector3d& got, const Vector3d& want, double rel) {
  const double scale = want.head<2>().norm();
  for (int i = 0; i < 3; ++i) {
    INFO("component " << i << ": got " << got[i] << " want " << want[i]);
    CHECK(std::abs(got[i] - want[i]) <= rel * std::max(std::abs(want[i]), 0.05 * scale));
  }
}

}  // namespace

TEST_CASE("make_tool splits the axial depth into discs and checks its input", "[milling][forces]") {
  ToolGeometry g;
  g.diameter = 0.01, g.teeth = 3, g.helix_angle = 30 * M_PI / 180;
  Tool t = make_tool(g, 1e-3, 0.3e-3);
  CHECK(t.discs == 4);
  CHECK(t.disc_thickness == Approx(0.25e-3));
  // helix lag of a disc at height z is z tan(beta) / R (Engin & Altintas 2001, Eq. 3)
  CHECK(t.disc_lag[3] == Approx(0.875e-3 * std::tan(g.helix_angle) / 0.005));
  CHECK(t.tooth_angle[2] == Approx(4 * M_PI / 3));
  g.pitch_angles = {1.0, 2.0};
  CHECK_THROWS_AS(make_tool(g, 1e-3, 1e-3), robomill::UserError);
  g.pitch_angles = {1.0, 2.0, 2 * M_PI - 3.0};
  CHECK(make_tool(g, 1e-3, 1e-3).tooth_angle[2] == Approx(3.0));
  CHECK_THROWS_AS(make_tool(g, -1e-3, 1e-3), robomill::UserError);
}

TEST_CASE("a tooth's radial direction by rotation equals the sine and cosine of its angle", "[milling][forces]") {
  // Reference: std::cos and std::sin of tooth_direction, the angle of Altintas' tooth position.
  // The rotation of the tooth's offset is the faster route the force and the erasers take; it must
  // agree to round-off at any spindle angle (a 6000 rpm run reaches 3800 rad in 6 s), for uneven
  // pitch, helix lag on several discs and either rotation.
  ToolGeometry g;
  g.teeth = 3;
  g.pitch_angles = {2.0, 2.2, 2 * M_PI - 4.2};
  g.helix_angle = 0.5235987755982988;
  for (Rotation rotation : {Rotation::clockwise, Rotation::counter_clockwise}) {
    g.rotation = rotation;
    const Tool tool = make_tool(g, 2e-3, 2.5e-4);
    REQUIRE(tool.discs == 8);
    REQUIRE(tool.tooth_offset.size() == size_t(tool.teeth * tool.discs));
    double worst = 0;
    for (double theta : {0.0, 0.3, -1.7, 12.5, 3769.9, 1e5 + 0.1}) {
      const Vector2d turn(std::cos(tool.direction * theta), std::sin(tool.direction * theta));
      for (int k = 0; k < tool.discs; ++k)
        for (int j = 0; j < tool.teeth; ++j) {
          const double psi = tooth_direction(tool, j, k, theta);
          worst = std::max(worst, (tooth_radial(tool, j, k, turn) - Vector2d(std::cos(psi), std::sin(psi))).norm());
        }
    }
    // the angle itself is rounded to an ulp of theta (1.5e-11 rad at 1e5 rad)
    CHECK(worst < 5e-11);
  }
}

TEST_CASE("mean cutting force of a rigid tool equals Altintas' closed-form average force",
          "[milling][forces]") {
  // Reference: Altintas' average force expressions (see altintas_mean_force). Our frame with the
  // workpiece below y = 0 and a clockwise tool is Altintas' down-milling frame as it is; a
  // counter-clockwise tool there is the mirror image (y -> -y) of his up-milling.
  const CuttingLaw law = test_law();
  const double D = 0.01, R = D / 2, a = 1e-3, f = 1e-5;
  struct Config {
    const char* name;
    Rotation rotation;
    double radial_depth;
  };
  for (Config cfg : {Config{"slot cw", Rotation::clockwise, D},
                     Config{"slot ccw", Rotation::counter_clockwise, D},
                     Config{"half down (cw)", Rotation::clockwise, R},
                     Config{"half up (ccw)", Rotation::counter_clockwise, R}}) {
    for (int teeth : {2, 3}) {
      SECTION(std::string(cfg.name) + " " + std::to_string(teeth) + " teeth") {
        ToolGeometry g;
        g.diameter = D, g.teeth = teeth, g.rotation = cfg.rotation;
        RigidCut cut;
        cut.tool = make_tool(g, a, a);
        cut.law = law;
        cut.feed = f;
        cut.yc = R - cfg.radial_depth;
        Vector3d mean = cut.run();
        Vector3d want;
        double ad = cfg.radial_depth / D;
        if (cfg.rotation == Rotation::clockwise) {
          want = altintas_mean_force(law, teeth, a, f, std::acos(2 * ad - 1), M_PI);
        } else {
          want = altintas_mean_force(law, teeth, a, f, 0, std::acos(1 - 2 * ad));
          want.y() = -want.y();
        }
        check_close(mean, want, 0.005);
      }
    }
  }
}

TEST_CASE("a helical tool has the same mean force as a straight one", "[milling][forces]") {
  // Reference: the closed form again; over a revolution each disc's phase lag averages out, and
  // with edge_per = edge_length the edge force is per helical edge length dS = db / cos(beta)
  // (Engin & Altintas 2001), so the closed form's edge coefficients are K / cos(beta).
  CuttingLaw law = test_law();
  law.edge_per = EdgeMeasure::edge_length;
  const double D = 0.01, a = 2e-3, f = 1e-5, beta = 30 * M_PI / 180;
  ToolGeometry g;
  g.diameter = D, g.teeth = 2, g.helix_angle = beta, g.rotation = Rotation::clockwise;
  RigidCut cut;
  cut.tool = make_tool(g, a, 0.5e-3);
  cut.law = law;
  cut.feed = f;
  cut.yc = 0;
  Vector3d mean = cut.run();
  CuttingLaw edge = law;
  edge.Kte /= std::cos(beta), edge.Kre /= std::cos(beta), edge.Kae /= std::cos(beta);
  check_close(mean, altintas_mean_force(edge, 2, a, f, M_PI / 2, M_PI), 0.005);
}

TEST_CASE("steady chip thickness of a rigid tool is f sin(phi)", "[milling][forces]") {
  // Reference: Martellotti's circular-path approximation h = f sin(phi) (Altintas ch. 2), whose
  // error for the true trochoidal path is O(f^2 / R), here 0.4 % of f.
  ToolGeometry g;
  g.diameter = 0.01, g.teeth = 2, g.rotation = Rotation::clockwise;
  RigidCut cut;
  cut.tool = make_tool(g, 1e-3, 1e-3);
  cut.law = test_law();
  cut.feed = 2e-5;
  cut.yc = -0.005;  // slot
  cut.steps_per_revolution = 720;
  cut.run();
  int engaged = 0;
  for (auto [phi, h] : cut.chip) {
    double want = phi > 0 && phi < M_PI ? cut.feed * std::sin(phi) : 0.0;
    INFO("phi " << phi << " h " << h << " f sin(phi) " << want);
    CHECK(std::abs(h - want) <= 0.01 * cut.feed);
    if (h > 0) ++engaged;
  }
  CHECK(engaged > 300);  // half a revolution per tooth engaged in a slot
}

TEST_CASE("the force Jacobian matches finite differences of the force", "[milling][forces]") {
  // Reference: central differences of cutting_force with respect to the tool centre.
  ToolGeometry g;
  g.diameter = 0.01, g.teeth = 3, g.rotation = Rotation::counter_clockwise;
  RigidCut cut;
  cut.tool = make_tool(g, 1e-3, 1e-3);
  cut.law = test_law();
  cut.feed = 5e-5;
  cut.revolutions = 2;
  cut.steps_per_revolution = 360;
  cut.run();
  ForceWorkspace ws(cut.tool);
  const double th = 2 * 2 * M_PI + 1.0;
  const Vector3d c(0.02 + 2 * 3 * 5e-5 + 1e-6, 0, 0);
  cutting_force(cut.tool, cut.law, *cut.surface, th, c, ws);
  Eigen::Matrix3d J = ws.dforce_dcentre;
  CHECK(ws.chip_thickness.maxCoeff() > 0);
  const double e = 1e-9;
  for (int i = 0; i < 2; ++i) {
    Vector3d d = Vector3d::Zero();
    d[i] = e;
    Vector3d fd = (cutting_force(cut.tool, cut.law, *cut.surface, th, c + d, ws) -
                   cutting_force(cut.tool, cut.law, *cut.surface, th, c - d, ws)) /
                  (2 * e);
    for (int r = 0; r < 3; ++r) CHECK(J(r, i) == Approx(fd[r]).margin(1e-3 * J.norm()));
  }
}

TEST_CASE("the book's Al 7075 job: mean forces with edge coefficients per axial depth and per edge length",
          "[milling][forces]") {
  // Reference: Altintas' closed-form mean forces (altintas_mean_force) with Altintas' Al 7075-T6
  // coefficients (Manufacturing Automation, 2nd ed.: Ktc 796, Krc 168.8, Kac 222 N/mm^2; Kte 27.7,
  // Kre 30.8, Kae 1.8 N/mm, identified from mean forces per unit axial depth), the job: a
  // 10 mm 3-flute end mill with a 30 deg helix, 1 mm deep, 0.05 mm per tooth. With edge_per =
  // axial_depth (the default) the closed form takes the book's values as they are; with
  // edge_length the same numbers mean 1 / cos(30 deg) = 15.5 % more edge force.
  CuttingLaw law;
  law.Ktc = 796e6, law.Krc = 168.8e6, law.Kac = 222e6;
  law.Kte = 27.7e3, law.Kre = 30.8e3, law.Kae = 1.8e3;
  const double D = 0.01, R = D / 2, a = 1e-3, f = 5e-5, beta = 30 * M_PI / 180;
  ToolGeometry g;
  g.diameter = D, g.teeth = 3, g.helix_angle = beta, g.rotation = Rotation::clockwise;
  for (EdgeMeasure per : {EdgeMeasure::axial_depth, EdgeMeasure::edge_length}) {
    for (double radial_depth : {D, 0.5 * R}) {
      SECTION(std::string(per == EdgeMeasure::axial_depth ? "axial_depth" : "edge_length") +
              (radial_depth == D ? " slot" : " a/D = 0.25 down-milling")) {
        RigidCut cut;
        cut.tool = make_tool(g, a, 0.25e-3);
        cut.law = law;
        cut.law.edge_per = per;
        cut.feed = f;
        cut.yc = R - radial_depth;
        const Vector3d mean = cut.run();
        CuttingLaw closed = law;
        if (per == EdgeMeasure::edge_length)
          closed.Kte /= std::cos(beta), closed.Kre /= std::cos(beta), closed.Kae /= std::cos(beta);
        const Vector3d want = altintas_mean_force(closed, 3, a, f, std::acos(2 * radial_depth / D - 1), M_PI);
        INFO("mean " << mean.transpose() << " closed form " << want.transpose());
        // The closed form's circular tooth path (h = f sin(phi)) is off the true trochoid by O(f / R):
        // in a slot its errors cancel (below 0.5 %); at a/D = 0.25 Fx is 1.3 % above it at f = 50 um
        // and 0.75 % at 25 um (the edge ramp is not involved: the teeth enter there at h = f sin(120 deg)).
        check_close(mean, want, radial_depth == D ? 0.005 : 0.015);
      }
    }
  }
}

TEST_CASE("the edge force phases in with the chip: no jump as a tooth enters", "[milling][forces]") {
  // Reference: continuity (Lipschitz). A tool beside a fresh block overlapping it by 0.5 mm: each
  // tooth tip enters the block's straight face and leaves it again, its chip growing from 0 and
  // back. With edge_ramp = 0 (the full edge force from h = 0) the force jumps by about Kte db at
  // every entry, whatever the sample spacing; with the ramp the largest change between samples
  // falls in proportion to the spacing.
  ToolGeometry g;
  g.diameter = 0.01, g.teeth = 2, g.rotation = Rotation::clockwise;
  const Tool tool = make_tool(g, 1e-3, 1e-3);
  const Surface surface(Surface::rectangle(0.08, 0.03), 1, 0.00125);
  const Vector3d c(0.04, 0.005 - 0.5e-3, 0);
  CuttingLaw law = test_law();
  const double edge = law.Kte * tool.disc_thickness;  // 20 N
  ForceWorkspace ws(tool);
  double entry = 0;
  auto largest_change = [&](double begin, double spacing, int samples, int& entries) {
    Vector3d previous = cutting_force(tool, law, surface, begin, c, ws);
    double h_prev = ws.chip_thickness(0, 0), largest = 0;
    entries = 0;
    for (int i = 1; i <= samples; ++i) {
      const Vector3d F = cutting_force(tool, law, surface, begin + spacing * i, c, ws);
      largest = std::max(largest, (F - previous).norm());
      if (h_prev <= 0 && ws.chip_thickness(0, 0) > 0) ++entries, entry = begin + spacing * i;
      h_prev = ws.chip_thickness(0, 0);
      previous = F;
    }
    return largest;
  };
  int entries = 0;
  largest_change(0, 1e-4, int(2 * M_PI / 1e-4), entries);  // where tooth 0 enters
  REQUIRE(entries == 1);
  // around that entry at 1e-6 and at 1e-7 rad (the tip moves 5 nm and 0.5 nm per sample)
  const double begin = entry - 2e-4;
  const double coarse = largest_change(begin, 1e-6, 3000, entries);
  CHECK(entries == 1);
  const double fine = largest_change(begin, 1e-7, 30000, entries);
  law.edge_ramp = 0;
  const double unsmoothed = largest_change(begin, 1e-7, 30000, entries);
  INFO("largest change between samples: " << coarse << " N at 1e-6 rad, " << fine << " N at 1e-7 rad, "
                                             << unsmoothed << " N without the ramp; Kte db " << edge << " N");
  CHECK(unsmoothed > 0.5 * edge);
  CHECK(fine < 0.2 * coarse);
  CHECK(fine < 0.01 * edge);
}
