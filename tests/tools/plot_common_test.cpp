// tools/plot_common.py (the plots' shared helpers): what the figures select and compute before
// anything is drawn -- the lobe drawn only where a boundary was found, the tooth period read off a
// force, and the note of how far two compared curves are apart.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {

// Runs a Python snippet with tools/ on its path (the interpreter the build found); its stdout.
std::string python(const std::string& name, const std::string& code) {
  const fs::path dir = robomill::test::scratch_dir(name);
  std::ofstream(dir / "snippet.py") << "import sys\nsys.path.insert(0, '" << ROBOMILL_SOURCE_DIR << "/tools')\n" << code;
  const auto r = robomill::test::run_command(std::string("'") + ROBOMILL_PYTHON + "' '" + (dir / "snippet.py").string() + "'");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  fs::remove_all(dir);
  return r.output;
}

}  // namespace

TEST_CASE("stability.png's lobe omits the speeds without a boundary below the search cap", "[tools][plot]") {
  // Reference: the rows' own verdicts (runtime/milling/case_lobes.cpp: bifurcation none = no
  // crossing up to --depth-max, its depth the cap; no_cut = the tool out of the cut). A lobe at
  // 4000-4200 rpm, none at 4300-4400, a hopf boundary at 4500, no cut at 4600, flip at 4700.
  const std::string out = python("plot_lobe_found", R"(
from plot_common import lobe_found
rows = [dict(spindle_speed_rpm=s, critical_depth_m=d, bifurcation=b) for s, d, b in [
    ("4200", "0.0011", "flip"), ("4000", "0.0009", "flip"), ("4100", "0.0010", "flip"),
    ("4300", "0.003", "none"), ("4400", "0.003", "none"), ("4500", "0.0025", "hopf"),
    ("4600", "nan", "no_cut"), ("4700", "0.0012", "flip")]]
runs, none = lobe_found(rows)
print(runs)
print(none)
)");
  CHECK(out == "[[(4000.0, 0.0009), (4100.0, 0.001), (4200.0, 0.0011)], [(4500.0, 0.0025)], [(4700.0, 0.0012)]]\n"
               "[4300.0, 4400.0, 4600.0]\n");
}

TEST_CASE("the tooth period read off a force equals the tooth-pass period", "[tools][plot]") {
  // Reference: analytic. A half-immersion pulse train |F| = sin(pi u / 0.4) for the first 40 % of
  // each tooth pass, zero after, at 6000 rpm with 3 teeth (T = 3.333 ms), on rows of 0.25 ms --
  // 13.33 rows a pass, so the entries' spacing alone would be 3.25 or 3.5 ms; 6 s of it.
  const std::string out = python("plot_tooth_period", R"(
import math
from plot_common import steady_window, tooth_period
T, dt = 60 / 6000 / 3, 2.5e-4
t = [k * dt for k in range(24000)]
f = [math.sin(math.pi * (x % T) / (0.4 * T)) if (x % T) < 0.4 * T and x > 0.3 else 0.0 for x in t]
p = tooth_period(t, f)
print(f"{p / T - 1:.6f}")
w = steady_window(t, f, p, 3)
print(f"{w[1] - w[0]:.9f} {w[0] > 0.3}")
print(tooth_period(t, [1.0 + 0.1 * math.sin(2 * math.pi * x / T) for x in t]))  # a slot: never out of the cut
)");
  std::istringstream lines(out);
  double relative = 1;
  std::string window, inside, slot;
  lines >> relative >> window >> inside >> slot;
  CHECK(std::abs(relative) < 1e-3);
  CHECK(std::stod(window) == Approx(0.01).epsilon(1e-3));  // 3 passes of 3.333 ms
  CHECK(inside == "True");                                   // within the cut, past its start
  CHECK(slot == "None");
}

TEST_CASE("the comparison note gives the largest difference of two curves", "[tools][plot]") {
  // Reference: analytic. b = a + 2e-3 sin(t) on a finer grid than a (a = t over 0..10, range 10):
  // max |b - a| = 2e-3 (at t = pi/2 + k pi), 0.02 % of the range, so they coincide; with 0.5 sin
  // (5 %) they do not.
  const std::string out = python("plot_coincidence", R"(
import math
from plot_common import coincidence, coincidence_note
ta = [0.01 * k for k in range(1001)]
tb = [0.005 * k for k in range(2001)]
for amplitude in (2e-3, 0.5):
    a, b = (ta, list(ta)), (tb, [x + amplitude * math.sin(x) for x in tb])
    worst, fraction = coincidence([a, b])
    print(f"{worst:.6g} {fraction:.6g}")
    print(coincidence_note([a, b], ["rigid", "flexible"], "mm"))
)");
  std::istringstream lines(out);
  std::string line;
  std::getline(lines, line);
  CHECK(line == "0.002 0.0002");
  std::getline(lines, line);
  // (the ± between them left out: the snippet's stdout encoding is the locale's)
  CHECK(line.rfind("rigid lies under flexible: flexible - rigid within ", 0) == 0);
  CHECK(line.substr(line.size() - 8) == "0.002 mm");
  std::getline(lines, line);
  CHECK(line == "0.5 0.05");
  std::getline(lines, line);
  CHECK(line == "flexible - rigid: largest |difference| 0.5 mm (5 % of the range)");
}
