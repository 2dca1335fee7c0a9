#include "milling/case_file.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>

#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/parameter_checks.hpp"
#include "core/toml_input.hpp"

namespace robomill::milling {
namespace {

struct Reader : TomlReader {
  // A table of the file; a required one that is missing is an error.
  const toml::table* table(const toml::table& root, const char* name, bool required) const {
    if (!root.get(name) && required) fail(nullptr, "missing table [" + std::string(name) + "]");
    return TomlReader::table(root, name);
  }
  Eigen::Vector2d point(const toml::node* n, const char* key) const {
    const toml::array* a = n ? n->as_array() : nullptr;
    if (!a || a->size() != 2 || !(*a)[0].value<double>() || !(*a)[1].value<double>())
      fail(n, "'" + std::string(key) + "' must be a point [x, y] in m");
    return Eigen::Vector2d(*(*a)[0].value<double>(), *(*a)[1].value<double>());
  }
  // One entry of a [dynamics] modes list: {frequency, damping_ratio, stiffness | mass | residue,
  // direction} (or {mass, damping, stiffness, direction}).
  DirectedMode directed_mode(const toml::node& item) const {
    const toml::table* m = item.as_table();
    if (!m) fail(&item, "a mode must be a table {frequency, damping_ratio, stiffness | mass | residue, direction}");
    check_known_keys(*m, {"frequency", "damping_ratio", "mass", "stiffness", "damping", "residue", "direction"},
                     "a mode", file);
    DirectedMode out;
    const toml::node* dn = m->get("direction");
    const toml::array* da = dn ? dn->as_array() : nullptr;
    if (!dn) fail(&item, "a mode of 'modes' needs 'direction = [dx, dy, dz]' (a unit vector in the case's axes)");
    if (!da || da->size() != 3 || !(*da)[0].value<double>() || !(*da)[1].value<double>() || !(*da)[2].value<double>())
      fail(dn, "'direction' must be [dx, dy, dz], three numbers");
    Eigen::Vector3d d(*(*da)[0].value<double>(), *(*da)[1].value<double>(), *(*da)[2].value<double>());
    const double largest = d.cwiseAbs().maxCoeff();
    if (!std::isfinite(largest) || !(largest > 0)) fail(dn, "'direction' must be a finite vector that is not zero");
    out.direction = (d / largest).normalized();  // a direction given as a mode shape's components
    if (const toml::node* rn = m->get("residue")) {
      const toml::array* ra = rn->as_array();
      if (!ra || ra->size() != 2 || !(*ra)[0].value<double>() || !(*ra)[1].value<double>())
        fail(rn, "'residue' must be [re, im] in m/N");
      const std::complex<double> R(*(*ra)[0].value<double>(), *(*ra)[1].value<double>());
      if (m->get("mass") || m->get("stiffness") || m->get("damping"))
        fail(rn, "a mode gives one of 'residue', 'mass' or 'stiffness'");
      auto f = number(*m, "frequency"), z = number(*m, "damping_ratio");
      if (!f || !z) fail(&item, "a residue mode needs 'frequency' (Hz) and 'damping_ratio'");
      try {
        out.mode = mode_from_residue(*f, *z, R);
      } catch (const UserError& e) {
        fail(rn, std::string("mode: ") + e.what());
      }
      out.residue = R;
      check_magnitudes(out.mode, item);
      return out;
    }
    out.mode = mode(item, *m);
    return out;
  }
  void check_magnitudes(const Mode& made, const toml::node& item) const {
    // as a model's parameters (core/parameter_checks.hpp): a 1e300 Hz mode has an infinite stiffness
    for (double v : {made.mass, made.damping, made.stiffness})
      if (!std::isfinite(v) || std::abs(v) > max_parameter_magnitude)
        fail(&item, "mode: its mass, damping or stiffness is more than 1e15 in magnitude (kg, N s/m, N/m): a unit mistake?");
  }
  Mode mode(const toml::node& item, const toml::table& t) const {
    const toml::table* m = &t;
    auto f = number(*m, "frequency"), z = number(*m, "damping_ratio");
    auto mass = number(*m, "mass"), k = number(*m, "stiffness"), c = number(*m, "damping");
    Mode made;
    try {
      if (f && z && mass && !k)
        made = mode_from_mass(*f, *z, *mass);
      else if (f && z && k && !mass)
        made = mode_from_modal(*f, *z, *k);
      else if (mass && k && c && !f && !z) {
        if (!(*mass > 0) || !(*k > 0) || *c < 0) throw UserError("mass, stiffness > 0, damping >= 0");
        made = Mode{*mass, *c, *k};
      } else
        throw UserError(
            "give {frequency (Hz), damping_ratio, mass (kg)}, {frequency, damping_ratio, "
            "stiffness (N/m)} or {mass, damping (N s/m), stiffness}");
    } catch (const UserError& e) {
      fail(&item, std::string("mode: ") + e.what());
    }
    check_magnitudes(made, item);
    return made;
  }
  std::vector<Mode> modes(const toml::table& t, const char* key) const {
    std::vector<Mode> out;
    const toml::node* n = t.get(key);
    if (!n) return out;
    const toml::array* a = n->as_array();
    if (!a) fail(n, "'" + std::string(key) + "' must be an array of modes");
    for (const auto& item : *a) {
      const toml::table* m = item.as_table();
      if (!m) fail(&item, "a mode must be a table {frequency, damping_ratio, mass|stiffness}");
      check_known_keys(*m, {"frequency", "damping_ratio", "mass", "stiffness", "damping"}, "a mode", file);
      out.push_back(mode(item, *m));
    }
    return out;
  }
};

}  // namespace

ModalDynamics read_dynamics_table(const std::string& file, const toml::table& dyn, const std::string& where,
                                  std::vector<int>* lines) {
  Reader r{{file}};
  check_known_keys(dyn, {"x", "y", "modes"}, where, file);
  ModalDynamics md;
  md.x = r.modes(dyn, "x");
  md.y = r.modes(dyn, "y");
  if (const toml::node* n = dyn.get("modes")) {
    const toml::array* a = n->as_array();
    if (!a) r.fail(n, "'modes' must be an array of modes {frequency, damping_ratio, stiffness | mass | residue, direction}");
    for (const auto& item : *a) {
      md.directed.push_back(r.directed_mode(item));
      if (lines) lines->push_back(toml_line(item));
    }
  }
  return md;
}

void check_real_modes(const std::string& file, const ModalDynamics& modes, const std::vector<int>& lines,
                      const std::string& what) {
  for (size_t i = 0; i < modes.directed.size(); ++i) {
    const std::complex<double> R = modes.directed[i].residue;
    if (R == 0.0 || residue_phase_error(R) <= max_residue_phase_error) continue;
    char text[500];
    std::snprintf(text, sizeof text,
                  "mode %zu's residue [%.4g, %.4g] is %.1f degrees from the -90 of a real mode (more than %.0f): a "
                  "complex mode, which %s cannot represent (a mass-spring-damper); ZOA takes it as measured "
                  "(--method zoa), or refit",
                  i + 1, R.real(), R.imag(), residue_phase_error(R) * 180 / M_PI, max_residue_phase_error * 180 / M_PI,
                  what.c_str());
    throw UserError(file + ":" + std::to_string(i < lines.size() ? lines[i] : 1) + ": " + text);
  }
}

ToolGeometry read_tool_table(const std::string& file, const toml::table& tool, bool shape_keys) {
  Reader r{{file}};
  ToolGeometry g;
  if (shape_keys)
    check_known_keys(tool, {"diameter", "teeth", "pitch_angles", "helix_angle", "runout_offset", "runout_angle",
                            "rotation", "shape", "corner_radius", "flute_length", "centre_cutting"},
                     "[tool]", file);
  else
    check_known_keys(tool, {"diameter", "teeth", "pitch_angles", "helix_angle", "runout_offset",
                            "runout_angle", "rotation"}, "[tool]", file);
  g.diameter = r.positive(tool, "diameter", "[tool]");
  // bounded before a surface grid is sized on it (cells of a quarter radius)
  if (g.diameter > 1) r.fail(tool.get("diameter"), "'diameter' of more than 1 m is not a milling tool");
  r.number(tool, "teeth", "[tool]");  // required
  g.teeth = *r.count(tool, "teeth", 1, 1000);
  if (const toml::node* n = tool.get("pitch_angles")) {
    const toml::array* a = n->as_array();
    if (!a) r.fail(n, "'pitch_angles' must be an array (rad)");
    for (const auto& x : *a) {
      if (!x.value<double>()) r.fail(&x, "pitch angles must be numbers (rad)");
      g.pitch_angles.push_back(*x.value<double>());
    }
  }
  g.helix_angle = r.number(tool, "helix_angle").value_or(0.0);
  g.runout_offset = r.number(tool, "runout_offset").value_or(0.0);
  g.runout_angle = r.number(tool, "runout_angle").value_or(0.0);
  if (auto rot = r.text(tool, "rotation")) {
    if (*rot == "cw")
      g.rotation = Rotation::clockwise;
    else if (*rot == "ccw")
      g.rotation = Rotation::counter_clockwise;
    else
      r.fail(tool.get("rotation"), "'rotation' must be \"cw\" or \"ccw\" (seen from +z)");
  }
  try {
    make_tool(g, 1e-3, 1e-3);
  } catch (const UserError& e) {
    r.fail(&tool, e.what());
  }

  return g;
}

ToolShape read_tool_shape(const std::string& file, const toml::table& tool, double diameter) {
  Reader r{{file}};
  ToolShape t;
  for (const char* key : {"shape", "corner_radius", "flute_length", "centre_cutting"})
    if (const toml::node* n = tool.get(key)) t.line = t.line ? std::min(t.line, toml_line(*n)) : toml_line(*n);
  const std::string shape = r.text(tool, "shape").value_or("flat");
  if (shape == "ball")
    t.shape = stock::EndShape::ball;
  else if (shape == "bull")
    t.shape = stock::EndShape::bull;
  else if (shape != "flat")
    r.fail(tool.get("shape"), "'shape' must be \"flat\", \"ball\" or \"bull\" (got \"" + shape + "\")");
  const double R = 0.5 * diameter;
  if (const toml::node* n = tool.get("corner_radius")) {
    if (t.shape != stock::EndShape::bull)
      r.fail(n, "'corner_radius' is a bull nose's (shape = \"bull\"); a ball's is its radius, a flat end mill has none");
    t.corner_radius = r.positive(tool, "corner_radius", "[tool]");
    if (!(t.corner_radius < R))
      r.fail(n, "'corner_radius' must be less than the tool's radius (diameter / 2); equal to it is shape = \"ball\"");
  } else if (t.shape == stock::EndShape::bull) {
    r.fail(tool.get("shape"), "a bull nose (shape = \"bull\") needs 'corner_radius' (m)");
  }
  if (tool.get("flute_length")) {
    t.flute_length = r.positive(tool, "flute_length", "[tool]");
    if (t.flute_length > 1) r.fail(tool.get("flute_length"), "'flute_length' of more than 1 m is not a milling tool");
  }
  if (const toml::node* n = tool.get("centre_cutting")) {
    if (!n->is_boolean()) r.fail(n, "'centre_cutting' must be true or false");
    t.centre_cutting = *n->value<bool>();
    if (t.shape == stock::EndShape::ball && !t.centre_cutting)
      r.fail(n, "a ball end mill's edge runs to its centre: 'centre_cutting = false' does not apply to it");
  }
  return t;
}

CuttingLaw read_cutting_table(const std::string& file, const toml::table& cut_law) {
  Reader r{{file}};
  CuttingLaw law;
  check_known_keys(cut_law, {"Ktc", "Krc", "Kac", "Kte", "Kre", "Kae", "edge_per"}, "[cutting]", file);
  law.Ktc = r.number(cut_law, "Ktc", "[cutting]");
  law.Krc = r.number(cut_law, "Krc", "[cutting]");
  law.Kac = r.number(cut_law, "Kac").value_or(0.0);
  law.Kte = r.number(cut_law, "Kte").value_or(0.0);
  law.Kre = r.number(cut_law, "Kre").value_or(0.0);
  law.Kae = r.number(cut_law, "Kae").value_or(0.0);
  // Published edge coefficients (Altintas' book, mean-force identification) are per axial depth.
  const std::string per = r.text(cut_law, "edge_per").value_or("axial_depth");
  if (per == "edge_length")
    law.edge_per = EdgeMeasure::edge_length;
  else if (per != "axial_depth")
    r.fail(cut_law.get("edge_per"), "'edge_per' must be \"axial_depth\" or \"edge_length\" (got \"" + per + "\")");
  if (!(law.Ktc > 0)) r.fail(cut_law.get("Ktc"), "'Ktc' must be positive");
  // Measured shear coefficients stay below about 1e10 N/m^2 (titanium, hardened steel) and edge
  // coefficients below about 1e6 N/m: a value a hundred times larger is a unit mistake, and one
  // far larger makes the lobe searches run on for minutes.
  for (const char* key : {"Ktc", "Krc", "Kac"})
    if (const auto* n = cut_law.get(key); n && std::abs(*n->value<double>()) > 1e12)
      r.fail(n, "'" + std::string(key) + "' is more than 1e12 N/m^2 in magnitude: a shear coefficient in N/m^2 (steel about 2e9)");
  for (const char* key : {"Kte", "Kre", "Kae"})
    if (const auto* n = cut_law.get(key); n && std::abs(*n->value<double>()) > 1e8)
      r.fail(n, "'" + std::string(key) + "' is more than 1e8 N/m in magnitude: an edge coefficient in N/m (steel about 2e4)");
  return law;
}

MillingCase read_milling_case(const std::string& path) {
  Reader r{{path}};
  const toml::table root = parse_case_file(path);
  MillingCase c;
  c.file = path;
  for (auto&& [k, v] : root)
    if (k != "tool" && k != "cutting" && k != "dynamics" && k != "cut" && k != "path" &&
        k != "workpiece" && k != "simulation" && k != "sdm")
      r.fail(&v, "unknown table or key '" + std::string(k.str()) + "'");

  c.tool = read_tool_table(path, *r.table(root, "tool", true), true);
  c.shape = read_tool_shape(path, *r.table(root, "tool", true), c.tool.diameter);
  c.law = read_cutting_table(path, *r.table(root, "cutting", true));

  c.modes = read_dynamics_table(path, *r.table(root, "dynamics", true), "[dynamics]", &c.mode_lines);
  if (c.modes.size() == 0) r.fail(root.get("dynamics"), "[dynamics] needs modes in 'x', 'y' or 'modes'");
  if (state_space(c.modes).directions.empty())
    r.fail(root.get("dynamics"), "[dynamics] has no mode that moves the tool in the cutting plane (x, y): every direction is along z");

  if (const toml::table* cut = r.table(root, "cut", false)) {
    c.has_cut = true;
    check_known_keys(*cut, {"radial_depth", "milling", "feed_per_tooth", "axial_depth", "spindle_speed_rpm",
                            "max_disc_thickness"},
                     "[cut]", path);
    c.radial_depth = r.positive(*cut, "radial_depth", "[cut]");
    if (c.radial_depth > c.tool.diameter * (1 + 1e-12))
      r.fail(cut->get("radial_depth"), "'radial_depth' exceeds the tool diameter");
    auto mode = r.text(*cut, "milling").value_or("down");
    if (mode != "up" && mode != "down") r.fail(cut->get("milling"), "'milling' must be \"up\" or \"down\"");
    c.up_milling = mode == "up";
    c.feed_per_tooth = r.number(*cut, "feed_per_tooth").value_or(1e-4);
    if (!(c.feed_per_tooth > 0)) r.fail(cut->get("feed_per_tooth"), "'feed_per_tooth' must be positive");
    if (!(c.feed_per_tooth < c.tool.diameter))
      r.fail(cut->get("feed_per_tooth"), "'feed_per_tooth' must be less than the tool's diameter");
    c.axial_depth = r.number(*cut, "axial_depth").value_or(0.0);
    if (!(c.axial_depth >= 0 && c.axial_depth <= 1))
      r.fail(cut->get("axial_depth"), "'axial_depth' must be from 0 to 1 m");
    if (auto s = r.number(*cut, "spindle_speed_rpm")) {
      if (!(*s > 0)) r.fail(cut->get("spindle_speed_rpm"), "'spindle_speed_rpm' must be positive");
      if (*s > max_spindle_speed_rpm) r.fail(cut->get("spindle_speed_rpm"), spindle_speed_too_high);
      if (*s < min_spindle_speed_rpm) r.fail(cut->get("spindle_speed_rpm"), spindle_speed_too_low);
      c.spindle_speed = *s * 2 * M_PI / 60;
    }
    c.max_disc_thickness = r.number(*cut, "max_disc_thickness").value_or(0.0);
    if (!(c.max_disc_thickness >= 0)) r.fail(cut->get("max_disc_thickness"), "'max_disc_thickness' must not be negative (m)");
  }
  if (const toml::table* p = r.table(root, "path", false)) {
    c.has_path = true;
    c.length_line = toml_line(*p);
    check_known_keys(*p, {"start", "spindle_speed_rpm", "feed_per_tooth", "axial_depth", "max_disc_thickness", "segments",
                          "lead_deg", "tilt_deg"},
                     "[path]", path);
    const toml::table* w = r.table(root, "workpiece", true);
    c.workpiece_line = toml_line(*w);
    if (const toml::node* poly = w->get("polygon")) {
      const toml::array* a = poly->as_array();
      if (!a || a->size() < 3) r.fail(poly, "'polygon' must be an array of at least 3 points");
      for (const auto& pt : *a) c.workpiece.push_back(r.point(&pt, "polygon"));
    } else {
      c.workpiece = Surface::rectangle(r.positive(*w, "width", "[workpiece]"),
                                       r.positive(*w, "height", "[workpiece]"));
    }
    c.axial_depth = r.positive(*p, "axial_depth", "[path]");
    if (c.axial_depth > 1) r.fail(p->get("axial_depth"), "'axial_depth' must be from 0 to 1 m");
    check_known_keys(*w, {"polygon", "width", "height", "stock", "resolution"}, "[workpiece]", path);
    const std::string stock = r.text(*w, "stock").value_or("layered");
    if (stock == "dexel")
      c.dexel = true;
    else if (stock != "layered")
      r.fail(w->get("stock"), "'stock' must be \"layered\" or \"dexel\" (got \"" + stock + "\")");
    if (w->get("resolution")) {
      if (!c.dexel) r.fail(w->get("resolution"), "'resolution' is the dexel stock's: it needs stock = \"dexel\"");
      c.resolution = r.positive(*w, "resolution", "[workpiece]");
      // a cell wider than a quarter of the tool's diameter would not carry the tool's outline
      if (c.resolution > 0.25 * c.tool.diameter)
        r.fail(w->get("resolution"), "'resolution' is more than a quarter of the tool diameter (the default is a hundredth)");
    } else if (c.dexel) {
      c.resolution = c.tool.diameter / 100;
    }
    if (c.dexel && c.tool.runout_offset != 0)
      r.fail(w->get("stock"), "the dexel stock's cut does not model runout yet: remove [tool] runout_offset or use the layered stock");
    // the tool axis against the feed (docs/milling.md)
    for (const char* key : {"lead_deg", "tilt_deg"}) {
      const toml::node* n = p->get(key);
      if (!n) continue;
      const double a = r.number(*p, key, "[path]");
      if (!std::isfinite(a) || std::abs(a) > 60)
        r.fail(n, "'" + std::string(key) + "' must be from -60 to 60 degrees (more puts the tool's side in the part)");
      if (!c.dexel)
        r.fail(n, "'" + std::string(key) +
                      "' tilts the tool, which the layered surface cannot represent (its discs stay on the workpiece "
                      "normal): use [workpiece] stock = \"dexel\"");
      (std::string(key) == "lead_deg" ? c.lead : c.tilt) = a * M_PI / 180;
    }
    if (c.shape.flute_length > 0 && c.shape.flute_length < c.axial_depth)
      r.fail(r.table(root, "tool", true)->get("flute_length"),
             "'flute_length' is shorter than [path] axial_depth: the shank would be in the material");
    c.spindle_speed = r.positive(*p, "spindle_speed_rpm", "[path]") * 2 * M_PI / 60;
    if (c.spindle_speed > max_spindle_speed_rpm * 2 * M_PI / 60) r.fail(p->get("spindle_speed_rpm"), spindle_speed_too_high);
    if (c.spindle_speed < min_spindle_speed_rpm * 2 * M_PI / 60) r.fail(p->get("spindle_speed_rpm"), spindle_speed_too_low);
    c.max_disc_thickness = r.number(*p, "max_disc_thickness").value_or(0.0);
    double fz = r.positive(*p, "feed_per_tooth", "[path]");
    if (!(fz < c.tool.diameter)) r.fail(p->get("feed_per_tooth"), "'feed_per_tooth' must be less than the tool's diameter");
    c.feed_per_tooth = fz;
    c.tool.rotation = c.tool.rotation;  // as given in [tool]
    double v = fz * c.tool.teeth * c.spindle_speed / (2 * M_PI);
    c.path = ToolPath(r.point(p->get("start"), "start"), v);
    const toml::node* segs = p->get("segments");
    const toml::array* a = segs ? segs->as_array() : nullptr;
    if (!a || a->empty()) r.fail(p, "[path] needs 'segments', e.g. [{line = [x, y]}, {arc_centre = [x, y], sweep = 1.57}]");
    for (const auto& s : *a) {
      const toml::table* seg = s.as_table();
      if (!seg) r.fail(&s, "a segment must be a table");
      try {
        if (const toml::node* to = seg->get("line"))
          c.path.line_to(r.point(to, "line"));
        else if (const toml::node* ctr = seg->get("arc_centre"))
          c.path.arc(r.point(ctr, "arc_centre"), r.number(*seg, "sweep", "[segment]"));
        else
          r.fail(&s, "a segment is {line = [x, y]} or {arc_centre = [x, y], sweep = rad}");
      } catch (const UserError& e) {
        if (std::string(e.what()).rfind(path, 0) == 0) throw;
        r.fail(&s, e.what());
      }
    }
  }
  if (!c.dexel && c.shape.line) {  // the layered surface's discs are a flat end mill's flank
    const toml::table& tool = *r.table(root, "tool", true);
    for (const char* key : {"shape", "corner_radius", "flute_length", "centre_cutting"})
      if (const toml::node* n = tool.get(key); n && toml_line(*n) == c.shape.line)
        r.fail(n, "'" + std::string(key) +
                      "' is a key of the dexel stock's tools: the layered surface models a flat end mill's flank "
                      "only: use a [path] over a [workpiece] with stock = \"dexel\"");
  }
  if (const toml::table* s = r.table(root, "simulation", false)) {
    check_known_keys(*s, {"tooth_periods", "steps_per_revolution", "steps_per_mode_period", "rho_infinity",
                          "surface_angle_step", "duration"},
                     "[simulation]", path);
    auto count = [&](const char* key, int& out) {
      if (auto v = r.count(*s, key, 1, 10000000)) out = *v;
    };
    count("tooth_periods", c.tooth_periods);
    count("steps_per_revolution", c.steps_per_revolution);
    count("steps_per_mode_period", c.steps_per_mode_period);
    if (c.steps_per_revolution < 30)
      r.fail(s->get("steps_per_revolution"), "'steps_per_revolution' must be at least 30 (seed Section II.C)");
    c.rho_infinity = r.number(*s, "rho_infinity").value_or(1.0);
    if (!(c.rho_infinity >= 0 && c.rho_infinity <= 1)) r.fail(s->get("rho_infinity"), "'rho_infinity' must be in [0, 1]");
    c.surface_angle_step = r.number(*s, "surface_angle_step").value_or(M_PI / 180);
    if (!(c.surface_angle_step > 0)) r.fail(s->get("surface_angle_step"), "'surface_angle_step' must be positive (rad)");
    if (c.surface_angle_step < min_surface_angle_step) r.fail(s->get("surface_angle_step"), surface_angle_step_too_small);
    if (c.surface_angle_step > max_surface_angle_step) r.fail(s->get("surface_angle_step"), surface_angle_step_too_large);
    c.duration = r.number(*s, "duration").value_or(0.0);
    if (!(c.duration >= 0)) r.fail(s->get("duration"), "'duration' must not be negative (s; 0: from tooth_periods)");
    for (const char* key : {"tooth_periods", "duration"})
      if (const toml::node* n = s->get(key)) c.length_line = toml_line(*n);
  }
  if (const toml::table* s = r.table(root, "sdm", false)) {
    check_known_keys(*s, {"intervals"}, "[sdm]", path);
    if (auto v = r.count(*s, "intervals", 2, 10000)) c.sdm_intervals = *v;
  }
  if (!c.has_cut && !c.has_path) r.fail(nullptr, "the case needs a [cut] or a [path]");
  return c;
}

StabilityProblem stability_problem(const MillingCase& c) {
  if (!c.has_cut) throw UserError(c.file + ":1: stability lobes need a [cut] (radial_depth, milling)");
  StabilityProblem p;
  p.modes = c.modes;
  p.teeth = c.tool.teeth;
  p.Kt = c.law.Ktc;
  p.Kn = c.law.Krc;
  immersion_angles(c.radial_depth, c.tool.diameter, c.up_milling, p.phi_start, p.phi_exit);
  return p;
}

StraightCut straight_cut(const MillingCase& c) {
  if (!c.has_cut) throw UserError(c.file + ":1: this needs a [cut] (radial_depth, milling)");
  StraightCut s;
  s.modes = c.modes;
  s.tool = c.tool;
  s.law = c.law;
  s.radial_depth = c.radial_depth;
  s.up_milling = c.up_milling;
  s.feed_per_tooth = c.feed_per_tooth;
  return s;
}

TimeDomainSettings time_domain_settings(const MillingCase& c) {
  TimeDomainSettings s;
  s.tooth_periods = c.tooth_periods;
  s.steps_per_revolution = c.steps_per_revolution;
  s.steps_per_mode_period = c.steps_per_mode_period;
  s.process.surface_angle_step = c.surface_angle_step;
  return s;
}

MillingScenario mill_scenario(const MillingCase& c) {
  check_real_modes(c.file, c.modes, c.mode_lines, "the time domain");
  if (!(c.spindle_speed > 0))
    throw UserError(c.file + ":1: 'spindle_speed_rpm' is needed to mill ([cut] or [path])");
  if (!(c.axial_depth > 0)) throw UserError(c.file + ":1: 'axial_depth' is needed to mill");
  {  // the run's steps, in floating point (an int of steps per tooth period could overflow)
    const double w_max = c.modes.max_natural_frequency();
    const double tooth_period = 2 * M_PI / (c.tool.teeth * c.spindle_speed);
    const double per_tooth = std::max(std::ceil(double(c.steps_per_revolution) / c.tool.teeth),
                                      std::ceil(tooth_period * w_max / (2 * M_PI) * c.steps_per_mode_period));
    const double duration = c.duration > 0 ? c.duration : c.has_path ? c.path.duration() : c.tooth_periods * tooth_period;
    const double steps = duration / tooth_period * per_tooth;
    if (!(steps <= max_milling_steps)) {
      char text[300];
      std::snprintf(text, sizeof text,
                    "the run is %.3g integration steps (%.3g s in steps of a tooth period / %.3g, from the spindle "
                    "speed, the teeth, the modes' highest frequency and steps_per_*), more than %.0e",
                    steps, duration, per_tooth, max_milling_steps);
      throw UserError(c.file + ":" + std::to_string(c.length_line) + ": " + text);
    }
  }
  MillingScenario sc;
  if (c.has_path) {
    sc.modes = c.modes;
    sc.tool = c.tool;
    sc.axial_depth = c.axial_depth;
    sc.max_disc_thickness = c.max_disc_thickness > 0 ? c.max_disc_thickness : c.axial_depth;
    sc.law = c.law;
    sc.spindle_speed = c.spindle_speed;
    sc.path = c.path;
    sc.workpiece = c.workpiece;
    sc.duration = c.duration > 0 ? c.duration : c.path.duration();
    sc.steps_per_tooth_period = steps_per_tooth_period(c.modes, c.tool.teeth, c.spindle_speed,
                                                       c.steps_per_revolution,
                                                       c.steps_per_mode_period);
    sc.rho_infinity = c.rho_infinity;
    sc.process.surface_angle_step = c.surface_angle_step;
  } else {
    sc = straight_cut_scenario(straight_cut(c), c.spindle_speed, c.axial_depth,
                               time_domain_settings(c));
    if (c.max_disc_thickness > 0) sc.max_disc_thickness = c.max_disc_thickness;
    if (c.duration > 0) sc.duration = c.duration;
    sc.rho_infinity = c.rho_infinity;
  }
  sc.dexel = c.dexel;
  sc.resolution = c.resolution;
  sc.shape = c.shape, sc.lead = c.lead, sc.tilt = c.tilt;
  try {  // the surface grid or the stock's lines, before the run allocates them
    const Tool tool = make_tool(sc.tool, sc.axial_depth, sc.max_disc_thickness);
    if (sc.dexel) {
      Eigen::Vector2d lo = sc.workpiece[0], hi = sc.workpiece[0];
      for (const auto& q : sc.workpiece) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
      stock::DexelStock::check_size(Eigen::Vector3d(hi.x() - lo.x(), hi.y() - lo.y(), 2 * sc.axial_depth), sc.resolution);
    } else {
      Surface::check_grid(sc.workpiece, tool.discs, sc.cell_size > 0 ? sc.cell_size : tool.radius / 4);
    }
  } catch (const UserError& e) {
    throw UserError(c.file + ":" + std::to_string(c.has_path ? c.workpiece_line : c.length_line) + ": " + e.what());
  }
  return sc;
}

}  // namespace robomill::milling
