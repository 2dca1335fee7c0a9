// The robot case's reader: the [controller], [trajectory] and [milling] tables, and what they change
// in the rest of the case (the duration of a G-code program, the step, the initial equilibrium).
// The run's providers and columns are in robot_machining.cpp.
#include "machining/robot_machining.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <algorithm>

#include "control/equilibrium.hpp"
#include "core/error.hpp"
#include "core/parameter_checks.hpp"
#include "core/toml_input.hpp"
#include "milling/case_file.hpp"
#include "milling/chatter.hpp"

namespace robomill::machining {
namespace {

struct Reader : TomlReader {
  // An array of numbers; `n` > 0: exactly n of them (one per joint).
  std::vector<double> numbers(const toml::table& t, const char* key, const char* unit, size_t n) const {
    const toml::node* node = t.get(key);
    const toml::array* a = node ? node->as_array() : nullptr;
    if (!a) fail(node ? node : &t, "'" + std::string(key) + "' must be an array of numbers (" + unit + ")" +
                                      (node ? "" : ", one per joint"));
    if (n > 0 && a->size() != n)
      fail(node, "'" + std::string(key) + "' has " + std::to_string(a->size()) + " numbers but the controller has " +
                     std::to_string(n) + " joints");
    std::vector<double> out;
    for (auto& v : *a) {
      if (!v.is_number()) fail(&v, "'" + std::string(key) + "' must hold numbers (" + unit + ")");
      out.push_back(*v.value<double>());
    }
    return out;
  }
  std::vector<std::string> names(const toml::table& t, const char* key) const {
    const toml::node* n = t.get(key);
    if (!n) return {};
    const toml::array* a = n->as_array();
    if (!a || a->empty()) fail(n, "'" + std::string(key) + "' must be an array of names");
    std::vector<std::string> out;
    for (auto& v : *a) {
      if (!v.is_string()) fail(&v, "'" + std::string(key) + "' must hold names");
      out.push_back(*v.value<std::string>());
    }
    return out;
  }
  std::array<std::string, 3> three_names(const toml::table& t, const char* key, std::array<std::string, 3> def) const {
    const std::vector<std::string> v = names(t, key);
    if (v.empty()) return def;
    if (v.size() != 3) fail(t.get(key), "'" + std::string(key) + "' must be 3 names");
    return {v[0], v[1], v[2]};
  }
  Eigen::Vector2d point(const toml::table& t, const char* key, const char* unit) const {
    const toml::node* n = t.get(key);
    const toml::array* a = n ? n->as_array() : nullptr;
    if (!a || a->size() != 2 || !(*a)[0].is_number() || !(*a)[1].is_number())
      fail(n ? n : &t, "'" + std::string(key) + "' must be [x, y] (" + unit + ")");
    return Eigen::Vector2d(*(*a)[0].value<double>(), *(*a)[1].value<double>());
  }
};

// [controller] force_compensation = { filter_hz, gain } and force = { direction, setpoint, kp, ki,
// start_time, max_shift, filter_hz }: one sensor, so one filter_hz.
void read_force_control(const Reader& r, const toml::table& ctl, ControllerSpec& c) {
  if (const toml::table* fc = r.table(ctl, "force_compensation")) {
    check_known_keys(*fc, {"filter_hz", "gain"}, "[controller] force_compensation", r.file);
    control::ForceCompensationSettings s;
    s.filter_hz = r.positive(*fc, "filter_hz", "force_compensation");
    if (auto g = r.number(*fc, "gain")) {
      if (*g < 0) r.fail(fc->get("gain"), "'gain' must not be negative (1: the whole measured force is cancelled)");
      s.gain = *g;
    }
    c.force_filter_hz = s.filter_hz;
    c.force_compensation = s;
  }
  if (const toml::table* f = r.table(ctl, "force")) {
    check_known_keys(*f, {"direction", "setpoint", "kp", "ki", "start_time", "max_shift", "filter_hz"},
                     "[controller] force", r.file);
    control::ForceLoopSettings s;
    const toml::node* dn = f->get("direction");
    const toml::array* da = dn ? dn->as_array() : nullptr;
    if (!da || (da->size() != 2 && da->size() != 3))
      r.fail(dn ? dn : f, "force: 'direction' must be [dx, dy] or [dx, dy, dz] (ground axes)");
    const std::vector<double> d = r.numbers(*f, "direction", "ground axes", da->size());
    s.direction = Eigen::Vector3d(d[0], d[1], d.size() == 3 ? d[2] : 0.0);
    if (!s.direction.allFinite() || !(s.direction.norm() > 0))
      r.fail(dn, "force: 'direction' must be a finite, non-zero vector");
    s.direction.normalize();
    s.setpoint = r.number(*f, "setpoint", "force");
    if (auto v = r.number(*f, "kp")) s.kp = *v;
    if (auto v = r.number(*f, "ki")) s.ki = *v;
    if (s.kp == 0 && s.ki == 0) r.fail(f, "force: give 'kp' (m/N) or 'ki' (m/(N s)), not both zero");
    s.start_time = c.start_time;
    if (auto v = r.number(*f, "start_time")) {
      if (*v < 0) r.fail(f->get("start_time"), "force: 'start_time' must not be negative (s)");
      s.start_time = *v;
    }
    if (f->get("max_shift")) s.max_shift = r.positive(*f, "max_shift", "force");
    if (f->get("filter_hz")) {
      const double hz = r.positive(*f, "filter_hz", "force");
      if (c.force_compensation && hz != c.force_filter_hz)
        r.fail(f->get("filter_hz"), "force: 'filter_hz' differs from force_compensation's: the controller has one force sensor");
      c.force_filter_hz = hz;
    }
    if (!(c.force_filter_hz > 0))
      r.fail(f, "force: give 'filter_hz' (Hz, the force sensor's cut-off) here or in force_compensation");
    c.force_loop = s;
  }
}

// The feed per tooth of every feed move (G1-G3) at the spindle speed: more than the tool's radius
// (the teeth's paths no longer overlap: a chip longer than the tooth) or below 0.1 um (a hundredth
// of a sharp edge's radius: no chip is formed, the 2.5-D surface's resolution is coarser) is not
// milling and is refused at its line; below 1 um it is told (F is mm/min: F15 meant as mm/s is
// 60 times slower).
void check_feeds_per_tooth(const MachiningSpec& spec) {
  const ControllerSpec& c = *spec.controller;
  const MillingSpec& m = *spec.milling;
  const control::Toolpath tp = control::Toolpath::read(c.toolpath, Eigen::Vector3d::Zero(), c.toolpath_limits);
  const double tooth_frequency = m.tool.teeth * m.spindle_speed / (2 * M_PI);
  double warned = -1;
  for (const control::ToolpathSegment& g : tp.segments()) {
    if (g.motion == 0) continue;
    const double fz = g.feed / tooth_frequency;
    char text[400];
    std::snprintf(text, sizeof text,
                  "%s:%d: F%.6g mm/min is %.4g um per tooth at %.6g rpm with %d teeth", c.toolpath.c_str(), g.line,
                  g.feed * 60000, fz * 1e6, m.spindle_speed * 30 / M_PI, m.tool.teeth);
    if (fz > 0.5 * m.tool.diameter)
      throw UserError(std::string(text) + ": more than the tool's radius, which is not milling (F is mm/min)");
    if (fz < min_feed_per_tooth)
      throw UserError(std::string(text) + ": below 0.1 um, which forms no chip (F is mm/min)");
    if (fz < min_warned_feed_per_tooth && g.feed != warned) {
      std::fprintf(stderr, "warning: %s: below 1 um the edge rubs rather than cuts (F is mm/min, not mm/s)\n", text);
      warned = g.feed;
    }
  }
}


// A dexel run's flute length when [milling.tool] gives none, in tool diameters: a standard-length
// end mill's flutes (docs/case-file.md).
constexpr double default_flute_diameters = 3;

// [milling] stock, resolution and [milling.tool] shape, corner_radius, flute_length,
// centre_cutting (the dexel stock's, docs/stock.md); the layered surface's own keys are refused
// with the dexel stock and the dexel stock's with the layered surface (nothing read is left unused).
void read_stock_keys(const Reader& r, const std::string& path, const toml::table& m, const toml::table& tool, MillingSpec& s) {
  const std::string stock = r.text(m, "stock").value_or("layered");
  if (stock != "layered" && stock != "dexel") r.fail(m.get("stock"), "'stock' must be \"layered\" or \"dexel\" (got \"" + stock + "\")");
  s.dexel = stock == "dexel";
  if (s.dexel) {
    const toml::node* wp = m.get("workpiece");
    if (!wp || !wp->as_table() || !wp->as_table()->get("size"))
      r.fail(m.get("stock"), "the dexel stock needs a box workpiece: workpiece = { size = [lx, ly, lz] } with its workpiece_pose");
    for (const char* k : {"max_disc_thickness", "surface_angle_step", "max_depth", "depth_tolerance", "max_tilt_deg", "plunge_tolerance"})
      if (m.get(k))
        r.fail(m.get(k), std::string("'") + k + "' is the layered surface's (its layers, chords and 2.5-D limits): the dexel stock has "
                             "'resolution' (docs/stock.md)");
    if (m.get("resolution")) s.resolution = r.positive(m, "resolution", "[milling]");
  } else if (m.get("resolution")) {
    r.fail(m.get("resolution"), "'resolution' is the dexel stock's: it needs stock = \"dexel\"");
  }
  // the tool's shape keys, as a milling case reads them; the layered surface models a flat end
  // mill's flank only
  const milling::ToolShape shape = milling::read_tool_shape(path, tool, s.tool.diameter);
  if (!s.dexel)
    for (const char* key : {"shape", "corner_radius", "flute_length", "centre_cutting"})
      if (const toml::node* n = tool.get(key))
        r.fail(n, "'" + std::string(key) + "' is a key of the dexel stock's tools: the layered surface models a flat end "
                   "mill's flank only: use [milling] stock = \"dexel\"");
  s.shape = shape.shape;
  s.corner_radius = shape.corner_radius;
  s.flute_length = shape.flute_length;
  s.centre_cutting = shape.centre_cutting;
}
}  // namespace

std::string MachiningSpec::where(const std::string& key) const {
  auto it = lines.find(key);
  if (it == lines.end()) it = lines.find(key.substr(0, key.find('.')));
  return it == lines.end() ? file : file + ":" + std::to_string(it->second);
}

MachiningSpec read_machining(const std::string& path) {
  const toml::table root = parse_case_file(path);
  Reader r{{path}};
  MachiningSpec spec;
  spec.file = path;
  auto remember = [&](const toml::table& t, const std::string& table, std::initializer_list<const char*> keys) {
    spec.lines[table] = toml_line(t);
    for (const char* k : keys)
      if (const toml::node* n = t.get(k)) spec.lines[table + "." + k] = toml_line(*n);
  };
  const toml::table* ctl = r.table(root, "controller");
  const toml::table* traj = r.table(root, "trajectory");
  if (traj && !ctl) r.fail(traj, "[trajectory] needs a [controller] to follow it");
  if (ctl) {
    check_known_keys(*ctl, {"joints", "actuators", "voltages", "feedback", "sample_rate", "start_time", "kp", "ki",
                            "kd", "derivative_cutoff", "output_limit", "link_lengths", "inverse_kinematics",
                            "task", "tool_frame", "ik_tolerance", "ik_max_iterations", "orientation_length",
                            "singular_threshold", "gravity_compensation", "force_compensation", "force",
                            "feedforward", "deflection_compensation"},
                     "[controller]", path);
    if (ctl->get("actuators") && ctl->get("voltages"))
      r.fail(ctl->get("voltages"), "give 'actuators' or 'voltages' (the same key), not both");
    ControllerSpec c;
    remember(*ctl, "controller", {"joints", "actuators", "voltages", "feedback", "link_lengths", "task", "start_time",
                                  "tool_frame", "gravity_compensation", "inverse_kinematics", "force_compensation", "force",
                                  "feedforward", "deflection_compensation"});
    if (spec.lines.count("controller.voltages")) spec.lines["controller.actuators"] = spec.lines["controller.voltages"];
    c.joints = r.names(*ctl, "joints");
    if (!ctl->get("kp")) r.fail(ctl, "[controller] needs 'kp' (V/rad), one per joint");
    const size_t n = c.joints.empty() ? 0 : c.joints.size();
    const std::vector<double> kp = r.numbers(*ctl, "kp", "V/rad", n);
    const size_t nj = kp.size();
    if (nj == 0) r.fail(ctl->get("kp"), "'kp' must have one number per joint");
    if (c.joints.empty())  // the seed's naming: q0, q1, ... and U0, U1, ...
      for (size_t i = 0; i < nj; ++i) c.joints.push_back("q" + std::to_string(i));
    c.actuators = r.names(*ctl, ctl->get("actuators") ? "actuators" : "voltages");
    if (c.actuators.empty())
      for (size_t i = 0; i < nj; ++i) c.actuators.push_back("U" + std::to_string(i));
    if (c.actuators.size() != nj)
      r.fail(ctl->get(ctl->get("actuators") ? "actuators" : "voltages"),
             "[controller] has " + std::to_string(nj) + " joints but " + std::to_string(c.actuators.size()) + " actuators");
    c.feedback = r.names(*ctl, "feedback");
    if (!c.feedback.empty() && c.feedback.size() != nj)
      r.fail(ctl->get("feedback"), "[controller] has " + std::to_string(nj) + " joints but " +
                                       std::to_string(c.feedback.size()) + " feedback coordinates");
    if (ctl->get("sample_rate")) {
      c.sample_rate = r.positive(*ctl, "sample_rate", "[controller]");
      // servo drives close their position loops at 1-10 kHz and their current loops at tens of
      // kHz; a joint controller sampled above 1 MHz is a unit mistake (and below the resolution
      // of a time of seconds in double precision at 1e15 Hz)
      if (c.sample_rate > max_sample_rate)
        r.fail(ctl->get("sample_rate"), "'sample_rate' is more than 1e6 Hz (a servo loop samples at 1-10 kHz)");
      // below 1 Hz the controller holds each voltage for seconds: not a loop (the seed's: 100 Hz)
      if (c.sample_rate < 1) r.fail(ctl->get("sample_rate"), "'sample_rate' is less than 1 Hz (a servo loop samples at 1-10 kHz)");
      spec.lines["controller.sample_rate"] = toml_line(*ctl->get("sample_rate"));
    }
    if (auto v = r.number(*ctl, "start_time")) {
      if (*v < 0) r.fail(ctl->get("start_time"), "'start_time' must not be negative (s)");
      c.start_time = *v;
    }
    const auto ki = r.numbers(*ctl, "ki", "V/(rad s)", nj), kd = r.numbers(*ctl, "kd", "V s/rad", nj);
    std::vector<double> cutoff(nj, 0.0), limit(nj, 0.0);
    if (ctl->get("derivative_cutoff")) cutoff = r.numbers(*ctl, "derivative_cutoff", "Hz", nj);
    if (ctl->get("output_limit")) limit = r.numbers(*ctl, "output_limit", "V", nj);
    for (size_t i = 0; i < nj; ++i) {
      if (!std::isfinite(kp[i]) || !std::isfinite(ki[i]) || !std::isfinite(kd[i]))
        r.fail(ctl->get("kp"), "[controller] gains must be finite numbers");
      // as a model parameter (core/parameter_checks.hpp): the seed's gains are 0.1-40 V/rad
      for (const auto& [key, gains] : {std::pair{"kp", &kp}, std::pair{"ki", &ki}, std::pair{"kd", &kd}})
        if (std::abs((*gains)[i]) > max_parameter_magnitude)
          r.fail(ctl->get(key), "[controller] '" + std::string(key) + "' of joint " + std::to_string(i) +
                                    " is more than 1e15 in magnitude (the seed's gains are 0.1-40 V/rad)");
      // legal (a joint wired the other way round) but usually a sign slip: told, not refused
      for (const auto& [key, gains] : {std::pair{"kp", &kp}, std::pair{"ki", &ki}, std::pair{"kd", &kd}})
        if ((*gains)[i] < 0 && ctl->get(key))
          std::fprintf(stderr, "warning: %s:%d: [controller] '%s' of joint %zu is negative (%g): the loop feeds back with the wrong sign\n",
                       path.c_str(), toml_line(*ctl->get(key)), key, i, (*gains)[i]);
      if (!(cutoff[i] >= 0)) r.fail(ctl->get("derivative_cutoff"), "'derivative_cutoff' must not be negative (Hz)");
      if (!(limit[i] >= 0)) r.fail(ctl->get("output_limit"), "'output_limit' must not be negative (V)");
      c.gains.push_back(control::PidGains{kp[i], ki[i], kd[i], cutoff[i], limit[i]});
    }
    if (auto ik = r.text(*ctl, "inverse_kinematics")) {
      if (*ik == "planar3r") c.ik = control::IkMethod::planar3r;
      else if (*ik != "numerical") r.fail(ctl->get("inverse_kinematics"), "'inverse_kinematics' must be \"numerical\" or \"planar3r\"");
    }
    if (c.ik == control::IkMethod::planar3r && nj != 3)
      r.fail(ctl->get("inverse_kinematics"), "the planar3r inverse kinematics needs 3 joints, the controller has " + std::to_string(nj));
    if (ctl->get("link_lengths")) {
      if (c.ik != control::IkMethod::planar3r)
        r.fail(ctl->get("link_lengths"), "'link_lengths' belongs to inverse_kinematics = \"planar3r\"");
      const auto L = r.numbers(*ctl, "link_lengths", "m", 3);
      for (double l : L)
        if (!(l > 0)) r.fail(ctl->get("link_lengths"), "'link_lengths' must be positive (m)");
      c.link_lengths = std::array<double, 3>{L[0], L[1], L[2]};
    }
    if (ctl->get("task")) {
      if (c.ik != control::IkMethod::numerical) r.fail(ctl->get("task"), "'task' belongs to the numerical inverse kinematics");
      c.task = r.names(*ctl, "task");
      try {
        const auto rows = control::task_rows(c.task);
        if (rows.size() > nj)
          r.fail(ctl->get("task"), "the task has " + std::to_string(rows.size()) + " rows but the controller only " +
                                       std::to_string(nj) + " joints");
      } catch (const UserError& e) {
        if (std::string(e.what()).find(path) == 0) throw;
        r.fail(ctl->get("task"), e.what());
      }
    }
    if (auto f = r.text(*ctl, "tool_frame")) c.tool_frame = *f;
    if (ctl->get("ik_tolerance")) c.numerical.tolerance = r.positive(*ctl, "ik_tolerance", "[controller]");
    if (ctl->get("orientation_length")) c.numerical.orientation_length = r.positive(*ctl, "orientation_length", "[controller]");
    if (ctl->get("singular_threshold")) c.numerical.singular_threshold = r.positive(*ctl, "singular_threshold", "[controller]");
    if (auto v = r.count(*ctl, "ik_max_iterations", 1, 1000000)) c.numerical.max_iterations = *v;
    read_force_control(r, *ctl, c);
    if (const toml::node* g = ctl->get("gravity_compensation")) {
      if (!g->is_boolean()) r.fail(g, "'gravity_compensation' must be true or false");
      c.gravity_compensation = *g->value<bool>();
    }
    if (const toml::node* d = ctl->get("deflection_compensation")) {
      // true: the force sensor of force_compensation / force, else one low-passed at 100 Hz; or
      // { filter_hz = ... }
      if (const toml::table* dt = d->as_table()) {
        // { force = "sensed" (default) | "predicted", filter_hz = ... (sensed only) }
        check_known_keys(*dt, {"filter_hz", "force"}, "[controller] deflection_compensation", path);
        if (dt->get("force")) {
          const std::string force = r.text(*dt, "force").value_or("");
          if (force == "predicted") c.deflection_force = control::DeflectionForce::predicted;
          else if (force != "sensed")
            r.fail(dt->get("force"), "deflection_compensation: 'force' must be \"sensed\" or \"predicted\"");
        }
        if (c.deflection_force == control::DeflectionForce::predicted) {
          if (dt->get("filter_hz"))
            r.fail(dt->get("filter_hz"), "deflection_compensation: 'filter_hz' is the force sensor's; the predicted force needs none");
        } else if (dt->get("filter_hz")) {
          const double hz = r.positive(*dt, "filter_hz", "deflection_compensation");
          if (c.force_filter_hz > 0 && hz != c.force_filter_hz)
            r.fail(dt->get("filter_hz"), "deflection_compensation: 'filter_hz' differs from the force tables': the controller has one force sensor");
          c.force_filter_hz = hz;
        } else if (!(c.force_filter_hz > 0)) {
          c.force_filter_hz = default_deflection_filter_hz;
        }
        c.deflection_compensation = true;
      } else if (d->is_boolean()) {
        c.deflection_compensation = *d->value<bool>();
        if (c.deflection_compensation && !(c.force_filter_hz > 0)) c.force_filter_hz = default_deflection_filter_hz;
      } else {
        r.fail(d, "'deflection_compensation' must be true, false or { force = \"sensed\" | \"predicted\", filter_hz = ... } (Hz, the force sensor's cut-off)");
      }
    }
    if (const toml::node* f = ctl->get("feedforward")) {
      if (!f->is_string() || !control::parse_feedforward(*f->value<std::string>(), c.feedforward))
        r.fail(f, "'feedforward' must be \"none\", \"velocity\", \"acceleration\" or \"inverse_dynamics\"");
    }
    if (traj) {
      if (auto v = r.number(*traj, "start_time")) {
        if (!(*v >= c.start_time)) r.fail(traj->get("start_time"), "'start_time' must not be before the controller's start_time (s)");
        c.motion_start = *v;
      }
    }
    if (traj && traj->get("toolpath")) {
      check_known_keys(*traj, {"toolpath", "acceleration", "rapid_speed", "start_time"}, "[trajectory]", path);
      remember(*traj, "trajectory", {"toolpath"});
      const std::string file = *r.text(*traj, "toolpath");
      c.toolpath = (std::filesystem::path(path).parent_path() / file).lexically_normal().string();
      if (traj->get("acceleration")) {
        c.toolpath_limits.acceleration = r.positive(*traj, "acceleration", "[trajectory]");
        // robots reach 1-30 m/s^2 along a path, the fastest linear-motor machines about 50
        if (c.toolpath_limits.acceleration > 1000)
          r.fail(traj->get("acceleration"), "'acceleration' is more than 1000 m/s^2 (100 g; a robot's path reaches 1-30 m/s^2)");
      }
      if (traj->get("rapid_speed")) c.toolpath_limits.rapid_speed = r.positive(*traj, "rapid_speed", "[trajectory]");
      try {  // read once now so that a bad program stops before anything runs
        c.toolpath_spindle_rpm = control::Toolpath::read(c.toolpath, Eigen::Vector3d::Zero(), c.toolpath_limits).spindle_speed_rpm;
      } catch (const UserError& e) {
        if (std::string(e.what()).rfind(c.toolpath, 0) == 0) throw;
        r.fail(traj->get("toolpath"), e.what());
      }
    } else if (traj) {
      check_known_keys(*traj, {"velocity", "duration", "start_time"}, "[trajectory]", path);
      const toml::node* vn = traj->get("velocity");
      const toml::array* va = vn ? vn->as_array() : nullptr;
      if (!va || (va->size() != 2 && va->size() != 3))
        r.fail(vn ? vn : traj, "'velocity' must be [vx, vy] or [vx, vy, vz] (m/s, ground axes)");
      for (size_t i = 0; i < va->size(); ++i) {
        if (!(*va)[i].is_number() || !std::isfinite(*(*va)[i].value<double>()))
          r.fail(vn, "'velocity' must hold finite numbers (m/s)");
        c.velocity[i] = *(*va)[i].value<double>();
      }
      if (auto v = r.number(*traj, "duration")) {
        if (*v < 0) r.fail(traj->get("duration"), "'duration' must not be negative (s)");
        c.motion_duration = *v;
      }
    }
    spec.controller = c;
  }
  if (const toml::table* m = r.table(root, "milling")) {
    check_known_keys(*m, {"tool_frame", "forces", "spindle_speed_rpm", "axial_depth",
                          "max_disc_thickness", "surface_angle_step", "workpiece",
                          "workpiece_origin", "workpiece_pose", "tool_axis", "max_depth", "max_tilt_deg",
                          "plunge_tolerance", "depth_tolerance", "tool", "cutting", "steps_per_revolution",
                          "tool_modes", "stock", "resolution"},
                     "[milling]", path);
    MillingSpec s;
    remember(*m, "milling", {"tool_frame", "forces", "spindle_speed_rpm", "axial_depth", "steps_per_revolution",
                             "workpiece", "workpiece_pose", "tool_axis", "max_depth", "max_disc_thickness",
                             "depth_tolerance", "max_tilt_deg", "tool", "stock", "resolution"});
    if (const toml::node* n = m->get("tool_frame")) {
      if (!n->is_string()) r.fail(n, "'tool_frame' must be the name of an output frame");
      s.tool_frame = *n->value<std::string>();
    }
    s.forces = r.three_names(*m, "forces", s.forces);
    const std::optional<double> program_rpm = spec.controller ? spec.controller->toolpath_spindle_rpm : std::nullopt;
    if (m->get("spindle_speed_rpm")) {
      s.spindle_speed = r.positive(*m, "spindle_speed_rpm", "[milling]") * M_PI / 30;
      if (s.spindle_speed > milling::max_spindle_speed_rpm * M_PI / 30)
        r.fail(m->get("spindle_speed_rpm"), milling::spindle_speed_too_high);
      if (s.spindle_speed < milling::min_spindle_speed_rpm * M_PI / 30)
        r.fail(m->get("spindle_speed_rpm"), milling::spindle_speed_too_low);
      if (program_rpm && std::abs(*program_rpm * M_PI / 30 - s.spindle_speed) > 1e-9 * s.spindle_speed)
        r.fail(m->get("spindle_speed_rpm"), "'spindle_speed_rpm' differs from the toolpath's S word");
    } else if (program_rpm) {
      s.spindle_speed = *program_rpm * M_PI / 30;
    } else {
      r.fail(m, "[milling] needs 'spindle_speed_rpm' (or an S word in the toolpath)");
    }
    if (auto axis = r.text(*m, "tool_axis")) {
      const std::string a = *axis;
      const bool minus = !a.empty() && a[0] == '-';
      const std::string name = minus ? a.substr(1) : a;
      if (name != "x" && name != "y" && name != "z")
        r.fail(m->get("tool_axis"), "'tool_axis' must be \"x\", \"y\", \"z\", \"-x\", \"-y\" or \"-z\" (the tool frame's axis from spindle to tip)");
      s.tool_axis = Eigen::Vector3d::Unit(name[0] - 'x') * (minus ? -1.0 : 1.0);
    }
    if (auto v = r.number(*m, "max_tilt_deg")) {
      if (!(*v > 0 && *v < 90)) r.fail(m->get("max_tilt_deg"), "'max_tilt_deg' must be in (0, 90) degrees");
      s.max_tilt = *v * M_PI / 180;
    }
    s.axial_depth = r.positive(*m, "axial_depth", "[milling]");
    if (m->get("max_disc_thickness")) s.max_disc_thickness = r.positive(*m, "max_disc_thickness", "[milling]");
    // tip wander within it is not a plunge, and the default layers keep their boundaries this far
    // below the programmed depth; beyond half the depth the cut's floor is not the model's
    s.depth_tolerance = 0.2 * s.axial_depth;
    if (m->get("depth_tolerance")) {
      s.depth_tolerance = r.positive(*m, "depth_tolerance", "[milling]");
      if (s.depth_tolerance > 0.5 * s.axial_depth)
        r.fail(m->get("depth_tolerance"), "'depth_tolerance' must be at most half of 'axial_depth' (m)");
    }
    if (m->get("surface_angle_step")) {
      s.surface_angle_step = r.positive(*m, "surface_angle_step", "[milling]");
      if (s.surface_angle_step < milling::min_surface_angle_step)
        r.fail(m->get("surface_angle_step"), milling::surface_angle_step_too_small);
      if (s.surface_angle_step > milling::max_surface_angle_step)
        r.fail(m->get("surface_angle_step"), milling::surface_angle_step_too_large);
    }
    if (m->get("steps_per_revolution")) {
      const double n = r.positive(*m, "steps_per_revolution", "[milling]");
      if (n < 30 || n > 100000 || n != std::floor(n))
        r.fail(m->get("steps_per_revolution"), "'steps_per_revolution' must be an integer of at least 30 (seed Section II.C) and at most 100000");
      s.steps_per_revolution = int(n);
    }
    const toml::table* tool = r.table(*m, "tool");
    const toml::table* cutting = r.table(*m, "cutting");
    if (!tool) r.fail(m, "[milling] needs a [milling.tool] table");
    if (!cutting) r.fail(m, "[milling] needs a [milling.cutting] table");
    s.tool = milling::read_tool_table(path, *tool, true);  // with the dexel stock's shape keys
    read_stock_keys(r, path, *m, *tool, s);
    s.law = milling::read_cutting_table(path, *cutting);
    if (s.dexel) {
      if (s.resolution > 0.25 * s.tool.diameter)
        r.fail(m->get("resolution"), "'resolution' is more than a quarter of the tool diameter (the default is a hundredth)");
      if (s.resolution == 0) s.resolution = s.tool.diameter / 100;
      if (s.flute_length == 0) s.flute_length = default_flute_diameters * s.tool.diameter;
    }
    // the tilt the 2.5-D surface represents (milling/process.hpp): max_tilt_deg at most that
    const double tilt_bound = milling::max_representable_tilt(0.5 * s.tool.diameter, s.axial_depth, s.depth_tolerance);
    if (s.max_tilt > tilt_bound) {
      char text[400];
      std::snprintf(text, sizeof text,
                    "'max_tilt_deg' = %.4g is more than the %.4g deg the 2.5-D surface represents for this tool and "
                    "depth (the end face's rim R sin(tilt) and the flank's shift axial_depth tan(tilt) within "
                    "depth_tolerance = %.3g um); a larger tilt needs a 3-D stock, which is not modelled",
                    s.max_tilt * 180 / M_PI, tilt_bound * 180 / M_PI, s.depth_tolerance * 1e6);
      r.fail(m->get("max_tilt_deg"), text);
    }
    if (!m->get("max_tilt_deg")) s.max_tilt = tilt_bound;
    const toml::table* wp = r.table(*m, "workpiece");
    if (!wp) r.fail(m, "[milling] needs 'workpiece = { size = [lx, ly, lz] }' or '{ width, height }' (m)");
    if (wp->get("size")) {
      check_known_keys(*wp, {"size"}, "[milling.workpiece]", path);
      const auto size = r.numbers(*wp, "size", "m", 3);
      for (double l : size)
        if (!(l > 0) || !std::isfinite(l)) r.fail(wp->get("size"), "'size' must be three positive lengths [lx, ly, lz] (m)");
      s.box = Eigen::Vector3d(size[0], size[1], size[2]);
      s.workpiece = milling::Surface::rectangle(size[0], size[1]);
      if (m->get("workpiece_origin")) r.fail(m->get("workpiece_origin"), "a box workpiece is placed by 'workpiece_pose = { origin, rpy }'");
      const toml::table* pose = r.table(*m, "workpiece_pose");
      if (!pose) r.fail(m, "[milling] needs 'workpiece_pose = { origin = [x, y, z], rpy = [roll, pitch, yaw] }' (m, rad) for a box");
      check_known_keys(*pose, {"origin", "rpy"}, "[milling.workpiece_pose]", path);
      const auto o = r.numbers(*pose, "origin", "m", 3);
      s.pose_origin = Eigen::Vector3d(o[0], o[1], o[2]);
      if (pose->get("rpy")) {  // fixed-axis roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll)
        const auto a = r.numbers(*pose, "rpy", "rad", 3);
        s.pose_rotation = (Eigen::AngleAxisd(a[2], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(a[1], Eigen::Vector3d::UnitY()) *
                           Eigen::AngleAxisd(a[0], Eigen::Vector3d::UnitX())).toRotationMatrix();
      }
      if (!s.pose_origin.allFinite() || !s.pose_rotation.allFinite()) r.fail(pose, "'workpiece_pose' must hold finite numbers");
      if (auto v = r.number(*m, "max_depth")) {
        if (!(*v > 0) || *v > size[2]) r.fail(m->get("max_depth"), "'max_depth' must be positive and at most the box's height lz");
        s.max_depth = *v;
      }
      if (m->get("plunge_tolerance")) s.plunge_tolerance = r.positive(*m, "plunge_tolerance", "[milling]");
      if (s.axial_depth >= size[2])
        r.fail(m->get("axial_depth"), "'axial_depth' is not less than the box's height lz: the tool would cut through the workpiece");
      // layers of the depth and the tolerance: the programmed depth is a tolerance above a boundary
      if (!m->get("max_disc_thickness")) s.max_disc_thickness = s.axial_depth + s.depth_tolerance;
    } else {
      check_known_keys(*wp, {"width", "height"}, "[milling.workpiece]", path);
      s.workpiece = milling::Surface::rectangle(r.positive(*wp, "width", "[milling.workpiece]"),
                                                r.positive(*wp, "height", "[milling.workpiece]"));
      if (!m->get("workpiece_origin")) r.fail(m, "[milling] needs 'workpiece_origin' = [x, y] (m, base frame)");
      for (const char* k : {"workpiece_pose", "max_depth", "plunge_tolerance"})
        if (m->get(k)) r.fail(m->get(k), std::string("'") + k + "' belongs to a box workpiece (workpiece = { size = [lx, ly, lz] })");
      s.workpiece_origin = r.point(*m, "workpiece_origin", "m");
      if (!m->get("max_disc_thickness")) s.max_disc_thickness = s.axial_depth;
    }
    if (const toml::table* tm = r.table(*m, "tool_modes")) {
      s.tool_modes = milling::read_dynamics_table(path, *tm, "[milling.tool_modes]", &s.tool_mode_lines);
      if (s.tool_modes.size() == 0) r.fail(m->get("tool_modes"), "[milling.tool_modes] needs modes in 'x', 'y' or 'modes'");
      milling::check_real_modes(path, s.tool_modes, s.tool_mode_lines, "the robot's loop");
      remember(*m, "milling", {"tool_modes"});
    }
    spec.milling = s;
  }
  if (spec.milling && spec.controller && !spec.controller->toolpath.empty()) check_feeds_per_tooth(spec);
  return spec;
}

double motion_start_time(const ControllerSpec& c) { return c.motion_start ? *c.motion_start : c.start_time; }

Eigen::Vector3d program_start(const MachiningSpec& spec, const CaseSpec& cs, const Model& model) {
  const ControllerSpec& c = *spec.controller;
  const std::string frame_name = !c.tool_frame.empty() ? c.tool_frame : spec.milling ? spec.milling->tool_frame : "tcp";
  const int frame = model.output_index(frame_name);
  if (frame < 0)
    throw UserError(spec.where(c.tool_frame.empty() ? "controller" : "controller.tool_frame") + ": [controller] model " +
                    model.name + " has no output frame '" + frame_name + "' to put the set point on");
  Eigen::VectorXd q0, qd0;
  initial_state(model, cs, q0, qd0);
  Data data(model);
  compute_outputs(model, data, 0, q0, Eigen::VectorXd::Zero(model.nq));
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  if (spec.milling && spec.milling->box) {
    origin = spec.milling->pose_origin;
    rotation = spec.milling->pose_rotation;
  } else if (spec.milling) {
    origin = Eigen::Vector3d(spec.milling->workpiece_origin.x(), spec.milling->workpiece_origin.y(), 0);
  }
  return rotation.transpose() * (data.output_position.col(frame) - origin);
}

namespace {
// A G-code case runs its whole program: a `duration` ending before it is refused at its line, an
// omitted one is the program's end plus the settling time (then its rows and steps are bounded).
void fit_duration_to_program(const MachiningSpec& spec, CaseSpec& cs) {
  const ControllerSpec& c = *spec.controller;
  const Model model = load_case_model(cs);  // where the tool starts sets the first move
  const control::Toolpath tp = control::Toolpath::read(c.toolpath, program_start(spec, cs, model), c.toolpath_limits);
  const double start = motion_start_time(c), end = start + tp.duration();
  char text[500];
  if (cs.lines.count("duration")) {
    if (cs.duration < end * (1 - 1e-12)) {
      std::snprintf(text, sizeof text,
                    "'duration' = %.6g s ends before the toolpath: %s takes %.6g s from the motion's start at %.6g s, "
                    "to t = %.6g s (give at least that, or omit 'duration': the program's end plus %g s)",
                    cs.duration, std::filesystem::path(c.toolpath).filename().string().c_str(), tp.duration(), start,
                    end, toolpath_settling_time);
      throw UserError(cs.where("duration") + ": " + text);
    }
    return;
  }
  cs.duration = end + toolpath_settling_time;
  std::snprintf(text, sizeof text, "the program's duration, %.6g s (the toolpath to t = %.6g s and %g s settling), ",
                cs.duration, end, toolpath_settling_time);
  if (cs.output_step > cs.duration)
    throw UserError(cs.file + ": 'output_step' is longer than " + text + "which 'duration' is when omitted");
  if (cs.duration / cs.output_step > 1e8)
    throw UserError(cs.file + ": " + text + "over 'output_step' is more than 1e8 output rows");
  if (cs.integrator.method != "cvode" && cs.integrator.step > cs.duration)
    throw UserError(cs.where("integrator.step") + ": 'step' is longer than " + text + "which 'duration' is when omitted");
  check_step_count(cs, cs.integrator.step, "integrator.step", "'step'");
}
}  // namespace

namespace {
// [initial] equilibrium = true: the statics solved with the controller's joints held at their
// initial values by its actuators (no controller: nothing held), the cutting forces zero, the
// case's [inputs] at t = 0; the solution becomes the case's initial state, at rest.
void start_at_equilibrium(const MachiningSpec& spec, CaseSpec& cs) {
  const Model model = load_case_model(cs);
  const std::string where = cs.where("initial.equilibrium") + ": [initial] equilibrium = true: ";
  for (const auto& [name, value] : cs.initial) {
    bool rate;
    if (initial_target(model, name, rate) >= 0 && rate && value != 0)
      throw UserError(cs.where("initial." + name) + ": '" + name +
                      "' is not zero, but [initial] equilibrium = true starts the run at rest");
  }
  Eigen::VectorXd q0, qd0;
  initial_state(model, cs, q0, qd0);
  Eigen::VectorXd u0 = Eigen::VectorXd::Zero(model.nu);
  TimeFunctionInputs(model, cs).evaluate(0, q0, qd0, u0);
  std::vector<int> held, actuators;
  if (spec.controller) {
    for (const std::string& j : spec.controller->joints) {
      const int i = model.coordinate_index(j);
      if (i < 0) throw UserError(spec.where("controller.joints") + ": [controller] model " + model.name + " has no coordinate '" + j + "'");
      // a joint named twice would be held twice and leave another free (found by the fuzzer)
      if (std::find(held.begin(), held.end(), i) != held.end())
        throw UserError(spec.where("controller.joints") + ": [controller] joints names '" + j + "' twice");
      held.push_back(i);
    }
    for (const std::string& a : spec.controller->actuators) {
      const int i = model.input_index(a);
      if (i < 0) throw UserError(spec.where("controller.actuators") + ": [controller] model " + model.name + " has no input '" + a + "'");
      if (std::find(actuators.begin(), actuators.end(), i) != actuators.end())
        throw UserError(spec.where("controller.actuators") + ": [controller] actuators names '" + a + "' twice");
      actuators.push_back(i);
    }
  }
  control::Equilibrium e;
  try {
    e = control::solve_equilibrium(model, q0, u0, held, actuators);
  } catch (const UserError& error) {
    throw UserError(where + error.what());
  }
  for (int i = 0; i < model.nq; ++i) {
    cs.initial[model.coordinate_names[i]] = e.q[i];
    cs.initial[model.coordinate_names[i] + "_dot"] = 0;
  }
  cs.equilibrium_inputs.assign(e.u.data(), e.u.data() + e.u.size());
}
}  // namespace

void apply_to_case(const MachiningSpec& spec, CaseSpec& cs) {
  // first: where the tool starts (the program's first move, the set point) is the static pose's
  if (cs.equilibrium) start_at_equilibrium(spec, cs);
  if (spec.controller && !spec.controller->toolpath.empty()) fit_duration_to_program(spec, cs);
  if (spec.milling && spec.milling->steps_per_revolution > 0) {
    cs.integrator.step = 2 * M_PI / spec.milling->spindle_speed / spec.milling->steps_per_revolution;
    // told at the spindle speed, which made the step
    const std::string problem = step_count_problem(cs, cs.integrator.step, "one revolution / 'steps_per_revolution'");
    if (!problem.empty()) throw UserError(spec.where("milling.spindle_speed_rpm") + ": " + problem);
  }
  // a controller that starts after the run has ended never acts: a unit or a key mistake
  if (spec.controller && !(spec.controller->start_time < cs.duration)) {
    char text[200];
    std::snprintf(text, sizeof text, "the controller's 'start_time' (%g s) is not before the run's end ('duration' %g s)",
                  spec.controller->start_time, cs.duration);
    throw UserError(spec.where("controller.start_time") + ": " + text);
  }
  // Each controller sample ends an integration step (an event), so the samples count as steps:
  // bounded as the steps are, before anything is allocated or run.
  if (spec.controller) {
    const double samples = std::max(0.0, cs.duration - spec.controller->start_time) * spec.controller->sample_rate;
    if (!(samples <= max_integration_steps)) {
      char text[200];
      std::snprintf(text, sizeof text,
                    "'sample_rate' = %g Hz over 'duration' makes %.3g controller samples (each one an integration "
                    "step), more than %.0e",
                    spec.controller->sample_rate, samples, max_integration_steps);
      throw UserError(spec.where("controller.sample_rate") + ": " + text);
    }
  }
}
}  // namespace robomill::machining
