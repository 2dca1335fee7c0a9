#include "control/toolpath.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>

#include "core/error.hpp"

namespace robomill::control {

Eigen::Vector3d ToolpathSegment::point(double s) const {
  const double f = length > 0 ? std::clamp(s / length, 0.0, 1.0) : 1.0;
  if (!arc) return from + f * (to - from);
  const double a = angle0 + f * sweep;
  return Eigen::Vector3d(centre.x() + radius * std::cos(a), centre.y() + radius * std::sin(a),
                         from.z() + f * (to.z() - from.z()));
}

double ToolpathSegment::distance(const Eigen::Vector3d& p, bool in_plane) const {
  auto norm = [&](Eigen::Vector3d d) {
    if (in_plane) d.z() = 0;
    return d.norm();
  };
  if (!arc) {
    Eigen::Vector3d d = to - from;
    if (in_plane) d.z() = 0;
    const double l2 = d.squaredNorm();
    Eigen::Vector3d q = p - from;
    if (in_plane) q.z() = 0;
    const double f = l2 > 0 ? std::clamp(q.dot(d) / l2, 0.0, 1.0) : 0.0;
    return norm(p - (from + f * (to - from)));
  }
  // the angle of p about the centre, as a fraction of the sweep from angle0
  double a = std::atan2(p.y() - centre.y(), p.x() - centre.x()) - angle0;
  if (sweep > 0) {
    a = std::fmod(a, 2 * M_PI);
    if (a < 0) a += 2 * M_PI;
  } else {
    a = std::fmod(a, 2 * M_PI);
    if (a > 0) a -= 2 * M_PI;
  }
  double best = std::min(norm(p - from), norm(p - to));
  const double f = a / sweep;  // within [0, 1] where p's angle is inside the arc
  if (f >= 0 && f <= 1) {
    const double angle = angle0 + f * sweep;
    const Eigen::Vector3d on(centre.x() + radius * std::cos(angle), centre.y() + radius * std::sin(angle),
                             from.z() + f * (to.z() - from.z()));
    best = std::min(best, norm(p - on));
  }
  return best;
}

long Toolpath::segment_index(double elapsed) const {
  if (segments_.empty()) return -1;
  const auto after = std::upper_bound(segments_.begin(), segments_.end(), elapsed,
                                      [](double t, const ToolpathSegment& g) { return t < g.start_time; });
  return std::max(0L, long(after - segments_.begin()) - 1);
}

double Toolpath::distance(const Eigen::Vector3d& p, double elapsed, bool in_plane) const {
  if (segments_.empty()) return (p - start_).norm();
  // the move under way at `elapsed` (the first before the motion starts, the last after it ends)
  const long k = segment_index(elapsed), n = long(segments_.size());
  double best = std::numeric_limits<double>::infinity();
  for (long i = std::max(0L, k - 8); i <= std::min(n - 1, k + 8); ++i)
    best = std::min(best, segments_[size_t(i)].distance(p, in_plane));
  return best;
}

namespace {
// Distance along a rest-to-rest trapezoid (acceleration a, top speed v, length L) at time t.
double trapezoid(double t, double L, double v, double a) {
  const double ta = v / a, la = 0.5 * v * ta, tc = (L - 2 * la) / v;
  if (t <= ta) return 0.5 * a * t * t;
  if (t <= ta + tc) return la + v * (t - ta);
  const double td = std::min(t - ta - tc, ta);
  return la + v * tc + v * td - 0.5 * a * td * td;
}
}  // namespace

Toolpath Toolpath::read(const std::string& path, const Eigen::Vector3d& start, const ToolpathLimits& limits) {
  std::ifstream in(path);
  if (!in) throw UserError(path + ": no such toolpath file");
  Toolpath tp;
  tp.file = path;
  tp.start_ = start;
  tp.acceleration_ = limits.acceleration;
  Eigen::Vector3d here = start;
  int motion = -1;  // modal G0..G3
  double feed = 0;  // m/s
  double t = 0;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    auto fail = [&](const std::string& what) { throw UserError(path + ":" + std::to_string(line) + ": " + what); };
    // strip comments
    std::string code;
    int depth = 0;
    for (char c : text) {
      if (c == ';') break;
      if (c == '(') ++depth;
      else if (c == ')') depth = std::max(0, depth - 1);
      else if (depth == 0) code += char(std::toupper(static_cast<unsigned char>(c)));
    }
    std::map<char, double> words;
    std::vector<int> gcodes;
    for (size_t i = 0; i < code.size();) {
      if (std::isspace(static_cast<unsigned char>(code[i]))) { ++i; continue; }
      const char letter = code[i];
      if (!std::isalpha(static_cast<unsigned char>(letter))) fail(std::string("'") + letter + "' is not a G-code word");
      const char* begin = code.c_str() + i + 1;
      char* end = nullptr;
      const double value = std::strtod(begin, &end);
      if (end == begin) fail(std::string("word '") + letter + "' has no number");
      i = size_t(end - code.c_str());
      if (letter == 'G') {
        const int g = int(std::lround(value));
        if (std::abs(value - g) > 1e-9) fail("G" + std::to_string(value) + " is not supported");
        gcodes.push_back(g);
      } else if (letter == 'M') {
        const int m = int(std::lround(value));
        if (m != 2 && m != 3 && m != 4 && m != 5 && m != 30) fail("M" + std::to_string(m) + " is not supported (M2, M3, M4, M5, M30)");
      } else if (letter == 'N') {
      } else if (std::string("XYZIJRFS").find(letter) != std::string::npos) {
        if (words.count(letter)) fail(std::string("word '") + letter + "' given twice");
        if (!std::isfinite(value)) fail(std::string("word '") + letter + "' is not a finite number");
        words[letter] = value;
      } else {
        fail(std::string("unknown word '") + letter + "' (supported: G0-G3, G17, G21, G90, X Y Z I J R F S, M, N)");
      }
    }
    for (int g : gcodes) {
      if (g <= 3) motion = g;
      else if (g == 20) fail("G20 (inches) is not supported: give millimetres (G21)");
      else if (g == 91) fail("G91 (incremental) is not supported: give absolute coordinates (G90)");
      else if (g == 18 || g == 19) fail("G" + std::to_string(g) + ": arcs only in the XY plane (G17)");
      else if (g != 17 && g != 21 && g != 90 && g != 94 && g != 61 && g != 64)
        fail("G" + std::to_string(g) + " is not supported (G0, G1, G2, G3, G17, G21, G90)");
    }
    if (words.count('F')) {
      if (!(words['F'] > 0)) fail("F must be a positive feed (mm/min)");
      feed = words['F'] / 60000;
    }
    if (words.count('S')) {
      if (!(words['S'] > 0)) fail("S must be a positive spindle speed (rpm)");
      if (tp.spindle_speed_rpm && *tp.spindle_speed_rpm != words['S'])
        fail("the spindle speed changes within the program: one S value per run is supported");
      tp.spindle_speed_rpm = words['S'];
    }
    const bool moves = words.count('X') || words.count('Y') || words.count('Z');
    if (!moves) {
      if (words.count('I') || words.count('J') || words.count('R')) fail("I, J or R without an end point");
      continue;
    }
    if (motion < 0) fail("a move before any G0, G1, G2 or G3");
    ToolpathSegment s;
    s.line = line;
    s.from = here;
    s.to = here;
    if (words.count('X')) s.to.x() = words['X'] / 1000;
    if (words.count('Y')) s.to.y() = words['Y'] / 1000;
    if (words.count('Z')) s.to.z() = words['Z'] / 1000;
    double speed = motion == 0 ? limits.rapid_speed : feed;
    if (motion != 0 && !(feed > 0)) fail("a feed move needs a feed F (mm/min) first");
    if (motion <= 1) {
      if (words.count('I') || words.count('J') || words.count('R')) fail("I, J or R on a G0/G1 line");
      s.length = (s.to - s.from).norm();
    } else {
      s.arc = true;
      const Eigen::Vector2d a = s.from.head<2>(), b = s.to.head<2>();
      const bool ccw = motion == 3;
      if (words.count('R')) {
        if (words.count('I') || words.count('J')) fail("give I/J or R, not both");
        const double r = words['R'] / 1000, d = (b - a).norm();
        if (d == 0) fail("an R arc needs an end point different from its start");
        if (std::abs(r) < d / 2 * (1 - 1e-9)) fail("R is smaller than half the chord");
        const double h = std::sqrt(std::max(0.0, r * r - d * d / 4));
        const Eigen::Vector2d mid = (a + b) / 2, dir = (b - a) / d, left(-dir.y(), dir.x());
        // the centre is on the left of the chord for a ccw arc shorter than half a turn
        const double side = (ccw ? 1 : -1) * (r > 0 ? 1 : -1);
        s.centre = mid + side * h * left;
      } else {
        if (!words.count('I') && !words.count('J')) fail("an arc needs I/J (centre offset) or R");
        s.centre = a + Eigen::Vector2d(words.count('I') ? words['I'] / 1000 : 0, words.count('J') ? words['J'] / 1000 : 0);
      }
      s.radius = (a - s.centre).norm();
      if (!(s.radius > 0)) fail("an arc of zero radius");
      if (std::abs((b - s.centre).norm() - s.radius) > 1e-6 + 1e-4 * s.radius)
        fail("the end point is not on the arc (its distance to the centre differs from the start's by more than 1 um)");
      s.angle0 = std::atan2(a.y() - s.centre.y(), a.x() - s.centre.x());
      double sweep = std::atan2(b.y() - s.centre.y(), b.x() - s.centre.x()) - s.angle0;
      if (ccw) { while (sweep <= 1e-12) sweep += 2 * M_PI; }
      else { while (sweep >= -1e-12) sweep -= 2 * M_PI; }
      s.sweep = sweep;
      s.length = std::hypot(s.radius * sweep, s.to.z() - s.from.z());
    }
    here = s.to;
    if (s.length == 0) continue;
    const double acc = limits.acceleration;
    s.motion = motion;
    s.feed = speed;
    s.peak_speed = std::min(speed, std::sqrt(s.length * acc));  // a triangle when too short
    s.duration = 2 * s.peak_speed / acc + (s.length - s.peak_speed * s.peak_speed / acc) / s.peak_speed;
    s.start_time = t;
    t += s.duration;
    tp.segments_.push_back(s);
  }
  return tp;
}

double Toolpath::travelled(double elapsed) const {
  if (segments_.empty() || elapsed <= 0) return 0;
  const ToolpathSegment& s = segments_[size_t(segment_index(elapsed))];
  const double local = elapsed - s.start_time;
  return local >= s.duration ? s.length : trapezoid(local, s.length, s.peak_speed, acceleration_);
}

Eigen::Vector3d Toolpath::position(double elapsed) const {
  if (segments_.empty() || elapsed <= 0) return start_;
  // binary search for the segment under way (no allocation)
  auto it = std::upper_bound(segments_.begin(), segments_.end(), elapsed,
                             [](double t, const ToolpathSegment& s) { return t < s.start_time; });
  const ToolpathSegment& s = *(it - 1);
  const double local = elapsed - s.start_time;
  if (local >= s.duration) return s.to;
  return s.point(trapezoid(local, s.length, s.peak_speed, acceleration_));
}

}  // namespace robomill::control
