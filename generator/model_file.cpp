#include "model_file.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "core/error.hpp"
#include "core/parameter_checks.hpp"
#include "core/toml_input.hpp"

namespace robomill::gen {
namespace {

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw UserError(file_ + ":" + std::to_string(line) + ": " + what);
  }
  static int line_of(const toml::node& n) { return toml_line(n); }

  void known_keys(const toml::table& t, std::initializer_list<const char*> keys,
                  const std::string& where) const {
    check_known_keys(t, keys, where, file_);
  }

  std::string string(const toml::table& t, const char* key, const std::string& where, int line,
                     const char* fallback = nullptr) const {
    const toml::node* n = t.get(key);
    if (!n) {
      if (fallback) return fallback;
      fail(line, where + " needs '" + key + "'");
    }
    if (!n->is_string()) fail(line_of(*n), "'" + std::string(key) + "' must be a string");
    return std::string(*n->value<std::string>());
  }

  double number(const toml::table& t, const char* key, double fallback) const {
    const toml::node* n = t.get(key);
    if (!n) return fallback;
    if (!n->is_number()) fail(line_of(*n), "'" + std::string(key) + "' must be a number");
    return finite(*n, "'" + std::string(key) + "'");
  }
  // NaN and infinities are never a parameter, a length or an initial value.
  double finite(const toml::node& n, const std::string& what) const {
    const double v = *n.value<double>();
    if (!std::isfinite(v)) fail(line_of(n), what + " must be a finite number");
    return v;
  }

  // An expression: a string to be parsed later, or a plain number.
  Text expression(const toml::node& n, const std::string& what) const {
    if (n.is_string()) return {std::string(*n.value<std::string>()), line_of(n)};
    if (n.is_number()) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.17g", finite(n, what));
      return {buf, line_of(n)};
    }
    fail(line_of(n), what + " must be a number or an expression in quotes");
  }
  Text expression(const toml::table& t, const char* key, const std::string& where, int line,
                  const char* fallback = nullptr) const {
    const toml::node* n = t.get(key);
    if (!n) {
      if (fallback) return {fallback, line};
      fail(line, where + " needs '" + key + "'");
    }
    return expression(*n, "'" + std::string(key) + "'");
  }
  std::array<Text, 3> vector3(const toml::table& t, const char* key, int line,
                              const char* fallback) const {
    const toml::node* n = t.get(key);
    if (!n) return {Text{fallback, line}, Text{fallback, line}, Text{fallback, line}};
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3)
      fail(line_of(*n), "'" + std::string(key) + "' must be an array of 3 expressions");
    return {expression((*a)[0], key), expression((*a)[1], key), expression((*a)[2], key)};
  }

  const toml::array* array_of_tables(const toml::table& root, const char* key) const {
    const toml::node* n = root.get(key);
    if (!n) return nullptr;
    const toml::array* a = n->as_array();
    if (!a || !a->is_array_of_tables())
      fail(line_of(*n), std::string("'") + key + "' must be written as [[" + key + "]] tables");
    return a;
  }

 private:
  std::string file_;
};

}  // namespace

ModelSpec parse_model_text(const std::string& text, const std::string& file) {
  Reader r(file);
  const toml::table root = parse_toml(text, file);
  ModelSpec m;
  m.file = file;
  m.source = text;
  r.known_keys(root,
               {"name", "description", "gravity", "inputs", "outputs", "parameters", "coordinates",
                "frames", "bodies", "beams", "efforts"},
               "the model file");
  m.name = r.string(root, "name", "the model file", 1);
  if (const auto* n = root.get("name")) m.line_of_name = Reader::line_of(*n);
  for (char c : m.name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_'))
      r.fail(m.line_of_name, "the model name '" + m.name + "' may hold only letters, digits and _");
  if (m.name.empty() || std::isdigit(static_cast<unsigned char>(m.name[0])))
    r.fail(m.line_of_name, "the model name must start with a letter");
  m.description = r.string(root, "description", "the model file", 1, "");
  m.gravity = r.vector3(root, "gravity", 1, "0");

  if (const auto* n = root.get("inputs")) {
    const toml::array* a = n->as_array();
    if (!a) r.fail(Reader::line_of(*n), "'inputs' must be an array of names");
    for (auto&& v : *a) {
      if (!v.is_string()) r.fail(Reader::line_of(v), "each input must be a name in quotes");
      m.inputs.push_back({std::string(*v.value<std::string>()), Reader::line_of(v)});
    }
  }
  if (const auto* n = root.get("outputs")) {
    const toml::array* a = n->as_array();
    if (!a) r.fail(Reader::line_of(*n), "'outputs' must be an array of frame names");
    for (auto&& v : *a) {
      if (!v.is_string()) r.fail(Reader::line_of(v), "each output must be a frame name in quotes");
      m.outputs.push_back({std::string(*v.value<std::string>()), Reader::line_of(v)});
    }
  }

  if (const auto* n = root.get("parameters")) {
    const toml::table* t = n->as_table();
    if (!t) r.fail(Reader::line_of(*n), "'parameters' must be a table: [parameters]");
    for (auto&& [k, v] : *t) {
      if (!v.is_number())
        r.fail(Reader::line_of(v), "parameter '" + std::string(k.str()) + "' must be a number (SI units)");
      const double value = r.finite(v, "parameter '" + std::string(k.str()) + "'");
      if (std::abs(value) > max_parameter_magnitude)  // (runtime/core/parameter_checks.hpp says why)
        r.fail(Reader::line_of(v), "parameter '" + std::string(k.str()) + "' " +
                                       check_magnitude(ROBOMILL_CHECK_POSITIVE, &value));
      m.parameters.push_back({std::string(k.str()), value, Reader::line_of(v)});
    }
  }

  if (const auto* a = r.array_of_tables(root, "coordinates")) {
    for (auto&& v : *a) {
      const toml::table& t = *v.as_table();
      int line = Reader::line_of(v);
      r.known_keys(t, {"name", "initial", "rate", "armature"}, "a coordinate");
      CoordinateSpec c;
      c.name = r.string(t, "name", "a coordinate", line);
      c.initial = r.number(t, "initial", 0);
      c.rate = r.number(t, "rate", 0);
      c.armature = r.expression(t, "armature", "coordinate '" + c.name + "'", line, "0");
      c.line = line;
      m.coordinates.push_back(c);
    }
  }

  if (const auto* a = r.array_of_tables(root, "frames")) {
    for (auto&& v : *a) {
      const toml::table& t = *v.as_table();
      int line = Reader::line_of(v);
      r.known_keys(t, {"name", "parent", "transform"}, "a frame");
      FrameSpec f;
      f.line = line;
      f.name = r.string(t, "name", "a frame", line);
      f.parent = r.string(t, "parent", "frame '" + f.name + "'", line, "ground");
      f.transform = r.expression(t, "transform", "frame '" + f.name + "'", line);
      m.frames.push_back(f);
    }
  }

  if (const auto* a = r.array_of_tables(root, "bodies")) {
    for (auto&& v : *a) {
      const toml::table& t = *v.as_table();
      int line = Reader::line_of(v);
      r.known_keys(t, {"name", "frame", "mass", "com", "inertia"}, "a body");
      BodySpec b;
      b.line = line;
      b.name = r.string(t, "name", "a body", line);
      const std::string where = "body '" + b.name + "'";
      if (!t.get("frame")) r.fail(line, where + " is on no frame: give 'frame'");
      b.frame = r.string(t, "frame", where, line);
      b.mass = r.expression(t, "mass", where, line);
      b.com = r.vector3(t, "com", line, "0");
      const toml::node* in = t.get("inertia");
      for (auto& x : b.inertia) x = {"0", line};
      if (in) {
        const toml::array* ia = in->as_array();
        if (!ia || !(ia->size() == 3 || ia->size() == 6))
          r.fail(Reader::line_of(*in),
                 where + ": 'inertia' must be [Ixx, Iyy, Izz] or [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]");
        for (size_t i = 0; i < ia->size(); ++i) b.inertia[i] = r.expression((*ia)[i], "inertia");
      }
      m.bodies.push_back(b);
    }
  }

  if (const auto* a = r.array_of_tables(root, "beams")) {
    for (auto&& v : *a) {
      const toml::table& t = *v.as_table();
      int line = Reader::line_of(v);
      r.known_keys(t, {"name", "frame", "end_frame", "length", "area", "young", "shear", "density", "iyy", "izz",
                       "torsion", "rayleigh_mass", "rayleigh_stiffness", "elements", "coordinates", "rotary_inertia"},
                   "a beam");
      BeamSpec b;
      b.line = line;
      b.name = r.string(t, "name", "a beam", line);
      const std::string where = "beam '" + b.name + "'";
      b.frame = r.string(t, "frame", where, line);
      b.end_frame = r.string(t, "end_frame", where, line);
      b.length = r.expression(t, "length", where, line);
      b.area = r.expression(t, "area", where, line);
      b.young = r.expression(t, "young", where, line);
      b.shear = r.expression(t, "shear", where, line);
      b.density = r.expression(t, "density", where, line);
      b.iyy = r.expression(t, "iyy", where, line);
      b.izz = r.expression(t, "izz", where, line);
      b.torsion = r.expression(t, "torsion", where, line);
      b.rayleigh_mass = r.expression(t, "rayleigh_mass", where, line, "0");
      b.rayleigh_stiffness = r.expression(t, "rayleigh_stiffness", where, line, "0");
      const double elements = r.number(t, "elements", 1);
      // bounded before anything is built: each element is 6 coordinates and a 12x12 matrix pair
      if (elements != std::floor(elements) || elements < 1 || elements > 1000)
        r.fail(t.get("elements") ? Reader::line_of(*t.get("elements")) : line,
               where + ": 'elements' must be a whole number from 1 to 1000");
      b.elements = static_cast<int>(elements);
      if (const toml::node* ri = t.get("rotary_inertia")) {
        if (!ri->is_boolean()) r.fail(Reader::line_of(*ri), where + ": 'rotary_inertia' must be true or false");
        b.rotary_inertia = *ri->value<bool>();
      }
      const toml::array* c = t.get("coordinates") ? t.get("coordinates")->as_array() : nullptr;
      if (!c) r.fail(line, where + " needs 'coordinates': 6 names per element (declared in [[coordinates]])");
      for (auto&& n : *c) {
        if (!n.is_string()) r.fail(Reader::line_of(n), where + ": coordinates are names in quotes");
        b.coordinates.push_back(std::string(*n.value<std::string>()));
      }
      if (static_cast<int>(b.coordinates.size()) != 6 * b.elements)
        r.fail(Reader::line_of(*t.get("coordinates")), where + ": needs " + std::to_string(6 * b.elements) +
                                                          " coordinates (6 per element), got " +
                                                          std::to_string(b.coordinates.size()));
      m.beams.push_back(b);
    }
  }

  if (const auto* a = r.array_of_tables(root, "efforts")) {
    for (auto&& v : *a) {
      const toml::table& t = *v.as_table();
      int line = Reader::line_of(v);
      EffortSpec e;
      e.line = line;
      const std::string type = r.string(t, "type", "an effort", line);
      const std::string where = "effort '" + type + "'";
      if (type == "generalized_force") {
        r.known_keys(t, {"type", "coordinate", "value"}, "a generalized_force");
        e.kind = EffortSpec::generalized_force;
        e.coordinate = r.string(t, "coordinate", where, line);
        e.value = r.expression(t, "value", where, line);
      } else if (type == "torque") {
        r.known_keys(t, {"type", "body", "reaction", "axis", "value"}, "a torque");
        e.kind = EffortSpec::torque;
        e.body = r.string(t, "body", where, line);
        e.reaction = r.string(t, "reaction", where, line, "ground");
        if (!t.get("axis")) r.fail(line, where + " needs 'axis' (in the body's frame)");
        e.axis = r.vector3(t, "axis", line, "0");
        e.value = r.expression(t, "value", where, line);
      } else if (type == "point_force") {
        r.known_keys(t, {"type", "frame", "point", "force"}, "a point_force");
        e.kind = EffortSpec::point_force;
        e.frame = r.string(t, "frame", where, line);
        e.point = r.vector3(t, "point", line, "0");
        if (!t.get("force")) r.fail(line, where + " needs 'force' (ground components)");
        e.force = r.vector3(t, "force", line, "0");
      } else if (type == "spring_damper") {
        r.known_keys(t,
                     {"type", "frame", "point", "other", "other_point", "stiffness", "damping",
                      "direction", "rest_length"},
                     "a spring_damper");
        e.kind = EffortSpec::spring_damper;
        e.frame = r.string(t, "frame", where, line);
        e.point = r.vector3(t, "point", line, "0");
        e.other = r.string(t, "other", where, line, "ground");
        e.other_point = r.vector3(t, "other_point", line, "0");
        e.stiffness = r.expression(t, "stiffness", where, line, "0");
        e.damping = r.expression(t, "damping", where, line, "0");
        e.has_direction = t.get("direction") != nullptr;
        e.direction = r.vector3(t, "direction", line, "0");
        e.rest_length = r.expression(t, "rest_length", where, line, "0");
        if (!e.has_direction && t.get("rest_length"))
          r.fail(line, where + ": 'rest_length' needs a 'direction' (the isotropic spring has none)");
      } else {
        r.fail(line, "unknown effort type '" + type +
                         "' (generalized_force, torque, point_force or spring_damper)");
      }
      m.efforts.push_back(e);
    }
  }
  return m;
}

ModelSpec read_model_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UserError(path + ": cannot read the model file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_model_text(text.str(), path);
}

}  // namespace robomill::gen
