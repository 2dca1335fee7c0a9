#include "control/toolpath.hpp"

#include <catch2/catch.hpp>
#include <fstream>

#include "core/error.hpp"
#include "test_support.hpp"

using namespace robomill;
using namespace robomill::control;

namespace {
Toolpath program(const std::string& text, const Eigen::Vector3d& start = Eigen::Vector3d::Zero()) {
  const auto dir = test::scratch_dir("toolpath");
  std::ofstream(dir / "path.nc") << text;
  return Toolpath::read((dir / "path.nc").string(), start, ToolpathLimits{0.5, 0.05});
}
std::string error_of(const std::string& text) {
  try {
    program(text);
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("a G1 line moves at the feed with the acceleration limit at both ends", "[control][toolpath]") {
  // Reference: rest-to-rest trapezoid kinematics. F600 = 10 mm/s, a = 0.5 m/s^2: ramps of
  // v/a = 20 ms over v^2/2a = 0.1 mm, cruise in between, duration L/v + v/a.
  const Toolpath tp = program("G21 G90 G17\nG1 X10 Y0 F600 ; along x\n");
  const double v = 0.01, a = 0.5, L = 0.01;
  CHECK(tp.duration() == Approx(L / v + v / a).epsilon(1e-12));
  CHECK(tp.position(0.01).x() == Approx(0.5 * a * 0.01 * 0.01).epsilon(1e-12));
  CHECK(tp.position(0.5).x() == Approx(0.5 * v * v / a + v * (0.5 - v / a)).epsilon(1e-12));
  CHECK(tp.position(tp.duration() - 0.01).x() == Approx(L - 0.5 * a * 0.01 * 0.01).epsilon(1e-12));
  CHECK((tp.position(5.0) - Eigen::Vector3d(0.01, 0, 0)).norm() < 1e-15);
  CHECK(tp.position(0.3).y() == 0);
}

TEST_CASE("G2 and G3 arcs stay on their circle and end where programmed", "[control][toolpath]") {
  // Reference: circle geometry. A quarter circle of radius 5 mm about (5, 0) mm from the origin
  // to (5, 5) mm: clockwise seen from +z (G2) goes through y > 0; given by I/J or by R it is the
  // same arc; at half its duration the symmetric profile is at half its length (45 degrees).
  const Toolpath ij = program("G1 X0 Y0 F300\nG2 X5 Y5 I5 J0\n");
  const Toolpath r = program("G1 X0 Y0 F300\nG2 X5 Y5 R5\n");
  REQUIRE(ij.segments().size() == 1);
  const ToolpathSegment& s = ij.segments()[0];
  CHECK(s.length == Approx(M_PI / 2 * 0.005).epsilon(1e-12));
  CHECK(s.sweep == Approx(-M_PI / 2).epsilon(1e-12));
  for (double t = 0; t <= ij.duration(); t += ij.duration() / 17) {
    const Eigen::Vector3d p = ij.position(t);
    CHECK((p.head<2>() - Eigen::Vector2d(0.005, 0)).norm() == Approx(0.005).epsilon(1e-12));
    CHECK(p.y() >= -1e-15);
    CHECK((r.position(t) - p).norm() < 1e-12);
  }
  const Eigen::Vector3d half = ij.position(ij.duration() / 2);
  CHECK(half.x() == Approx(0.005 - 0.005 * std::cos(M_PI / 4)).epsilon(1e-9));
  CHECK(half.y() == Approx(0.005 * std::sin(M_PI / 4)).epsilon(1e-9));
  CHECK((ij.position(1e3) - Eigen::Vector3d(0.005, 0.005, 0)).norm() < 1e-15);
  // G3 the other way round: through y < 0, three quarters of the circle
  const Toolpath ccw = program("G1 X0 Y0 F300\nG3 X5 Y5 I5 J0\n");
  CHECK(ccw.segments()[0].sweep == Approx(3 * M_PI / 2).epsilon(1e-12));
  CHECK(ccw.position(ccw.duration() / 2).y() == Approx(-0.005 * std::sin(M_PI / 4)).epsilon(1e-9));
  // G0 runs at the rapid speed; S is read
  const Toolpath rapid = program("S8000 M3\nG0 X0 Y0 Z50\n", Eigen::Vector3d(0, 0, 0.04));
  CHECK(rapid.duration() == Approx(0.01 / 0.05 + 0.05 / 0.5).epsilon(1e-12));
  CHECK(*rapid.spindle_speed_rpm == 8000);
}

TEST_CASE("bad G-code names the file and line", "[control][toolpath]") {
  // Reference: the brief's rule for bad input (FILE:LINE: what is wrong).
  CHECK(error_of("G1 X1 F100\nG1 X2 Q4\n").find("path.nc:2: unknown word 'Q'") != std::string::npos);
  CHECK(error_of("G20\n").find("path.nc:1: G20 (inches) is not supported") != std::string::npos);
  CHECK(error_of("G90\nG91\n").find("path.nc:2: G91 (incremental)") != std::string::npos);
  CHECK(error_of("G1 X5\n").find("path.nc:1: a feed move needs a feed F") != std::string::npos);
  CHECK(error_of("G1 X0 F100\nG2 X5 Y5 I4 J0\n").find("path.nc:2: the end point is not on the arc") != std::string::npos);
  CHECK(error_of("G18\n").find("path.nc:1: G18: arcs only in the XY plane") != std::string::npos);
  CHECK(error_of("G1 F100\nX1\nG2 X2 Y0 R0.1\n").find("path.nc:3: R is smaller than half the chord") != std::string::npos);
  CHECK(error_of("S100\nS200\n").find("path.nc:2: the spindle speed changes") != std::string::npos);
}

TEST_CASE("every move's time and top speed are the trapezoid's or the triangle's", "[control][toolpath]") {
  // Reference: rest-to-rest kinematics at a = 0.5 m/s^2. A move of length L at feed v takes
  // L/v + v/a when it reaches v (L >= v^2/a), else it peaks at sqrt(a L) and takes 2 sqrt(L/a).
  // F900 = 15 mm/s needs 0.45 mm: the 20 mm line and the R5 quarter arc (7.85 mm) reach it, the
  // 0.2 mm line does not (peak 10 mm/s); G0 at the rapid speed 50 mm/s needs 5 mm, its 2 mm peak
  // sqrt(a L) = 31.6 mm/s.
  const Toolpath tp = program("G1 X20 F900\nG1 X20.2\nG3 X25.2 Y5 R5\nG0 Z2\n");
  REQUIRE(tp.segments().size() == 4);
  const double a = 0.5, v = 0.015;
  const auto& s = tp.segments();
  CHECK(s[0].motion == 1);
  CHECK(s[0].feed == Approx(v).epsilon(1e-15));
  CHECK(s[0].reaches_feed());
  CHECK(s[0].peak_speed == Approx(v).epsilon(1e-15));
  CHECK(s[0].duration == Approx(0.02 / v + v / a).epsilon(1e-12));
  CHECK_FALSE(s[1].reaches_feed());
  CHECK(s[1].peak_speed == Approx(std::sqrt(a * 2e-4)).epsilon(1e-9));
  CHECK(s[1].duration == Approx(2 * std::sqrt(2e-4 / a)).epsilon(1e-9));
  CHECK(s[2].motion == 3);
  CHECK(s[2].reaches_feed());
  CHECK(s[2].duration == Approx(M_PI / 2 * 0.005 / v + v / a).epsilon(1e-12));
  CHECK(s[3].motion == 0);
  CHECK(s[3].feed == Approx(0.05).epsilon(1e-15));
  CHECK_FALSE(s[3].reaches_feed());
  CHECK(s[3].peak_speed == Approx(std::sqrt(a * 2e-3)).epsilon(1e-9));
  double total = 0;
  for (const auto& g : s) {
    CHECK(g.start_time == Approx(total).margin(1e-15));
    total += g.duration;
  }
  CHECK(tp.duration() == Approx(0.02 / v + v / a + 2 * std::sqrt(2e-4 / a) + M_PI / 2 * 0.005 / v + v / a +
                                2 * std::sqrt(2e-3 / a)).epsilon(1e-12));
}

TEST_CASE("the contour error is the distance to the programmed path near the move under way", "[control][toolpath]") {
  // Reference: plane geometry, by hand. A line X0 -> X10 at Y0, a clockwise quarter circle of 5 mm
  // about (10, -5) to (15, -5), a counter-clockwise arc about (20, -5) from (15, -5) round to (20, 0) (three quarters of a
  // turn), all at Z-1.
  const Toolpath tp = program("G21 G90 G17\nG1 X10 Y0 Z-1 F600\nG2 X15 Y-5 I0 J-5\nG3 X20 Y0 I5 J0\n",
                              Eigen::Vector3d(0, 0, -1e-3));
  const double mm = 1e-3;
  auto at = [&](double x, double y, double z, double elapsed) { return tp.distance(mm * Eigen::Vector3d(x, y, z), elapsed) / mm; };
  const double end = tp.duration();
  CHECK(at(5, 0.3, -1, 0.5) == Approx(0.3).margin(1e-12));                    // beside the line
  CHECK(at(5, 0, -0.6, 0.5) == Approx(0.4).margin(1e-12));                    // above it: z counts
  CHECK(at(-2, 0, -1, 0.0) == Approx(2).margin(1e-12));                       // before its start
  const double c = std::sqrt(0.5);
  CHECK(at(10 + 5.2 * c, -5 + 5.2 * c, -1, 1.2) == Approx(0.2).epsilon(1e-12));  // outside the cw arc
  CHECK(at(10 + 4.9 * c, -5 + 4.9 * c, -1, 1.2) == Approx(0.1).epsilon(1e-12));  // inside it
  CHECK(at(20 - 4.7 * c, -5 - 4.7 * c, -1, end) == Approx(0.3).epsilon(1e-12));  // inside the ccw arc
  // on the far side of the cw arc's circle its nearest point is an end (15, -5), 7.43 mm away; the
  // ccw arc (three quarters of a turn, through (20, -10)) passes nearer: |(10, -10.5) - (20, -5)| - 5
  CHECK(at(10, -10.5, -1, 1.2) == Approx(std::hypot(10, 5.5) - 5).epsilon(1e-12));
  // in the plane: z ignored
  CHECK(tp.distance(mm * Eigen::Vector3d(5, 0.3, 4), 0.5, true) / mm == Approx(0.3).margin(1e-12));
  // a helix (Z-1 to Z-2 over half a turn of 5 mm): at the point at p's angle
  const Toolpath helix = program("G21 G90 G17\nG3 X10 Y0 Z-2 I5 J0 F600\n", Eigen::Vector3d(0, 0, -1e-3));
  CHECK(helix.distance(mm * Eigen::Vector3d(5, -5.5, -1.5), 0.5) / mm == Approx(0.5).epsilon(1e-9));
}
