#include "mechanics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "beam_element.hpp"
#include "core/error.hpp"
#include "core/parameter_checks.hpp"

namespace robomill::gen {
using GiNaC::ex;
using Mat3 = std::array<std::array<ex, 3>, 3>;
using Vec3 = std::array<ex, 3>;

namespace {

const char* const axis_name[3] = {"x", "y", "z"};
// Kinematics of one frame: rotation to ground, origin in ground, angular velocity in own axes.
struct FrameKinematics {
  Mat3 R;
  Vec3 p;
  Vec3 w;
};

class Builder {
 public:
  Builder(const ModelSpec& spec, Equations& eq, Formulation formulation, JacobianMethod jacobians)
      : spec_(spec), eq_(eq), g_(eq.graph), formulation_(formulation), jacobians_(jacobians) {}

  void run() {
    declare_symbols();
    resolve_frames();
    check_bodies();
    check_coordinate_use();
    collect_parameter_checks();
    if (formulation_ == Formulation::recursive && recursion_applies()) {
      recursive();
    } else {
      bodies();
      beams();
      efforts();
    }
    finish();
    check_mass_matrix();
    mass_times_acceleration();  // last: the nodes of the other functions keep their names
  }

 private:
  [[noreturn]] void fail(int line, const std::string& what) const {
    throw UserError(spec_.file + ":" + std::to_string(line) + ": " + what);
  }

  // ------------------------------------------------------------------ symbols and parsing
  void declare(const std::string& name, int line, const std::string& what) {
    if (name.empty()) fail(line, what + " has an empty name");
    for (char c : name)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_'))
        fail(line, what + " '" + name + "': names may hold only letters, digits and _");
    if (std::isdigit(static_cast<unsigned char>(name[0])))
      fail(line, what + " '" + name + "' must start with a letter");
    static const std::set<std::string> reserved = {"t", "pi", "sin", "cos", "tan", "exp", "log",
                                                   "sqrt", "pow", "abs", "ground", "I", "Pi"};
    if (reserved.count(name)) fail(line, what + " may not be called '" + name + "' (reserved)");
    if (auto it = declared_.find(name); it != declared_.end())
      fail(std::max(line, it->second), "'" + name + "' is defined twice (lines " +
                                           std::to_string(std::min(line, it->second)) + " and " +
                                           std::to_string(std::max(line, it->second)) + ")");
    declared_[name] = line;
  }

  void declare_symbols() {
    for (const auto& c : spec_.coordinates) declare(c.name, c.line, "coordinate");
    for (const auto& c : spec_.coordinates) declare(c.name + "_dot", c.line, "rate of coordinate");
    for (const auto& u : spec_.inputs) declare(u.text, u.line, "input");
    for (const auto& p : spec_.parameters) declare(p.name, p.line, "parameter");
    if (spec_.coordinates.empty()) fail(1, "the model has no [[coordinates]]");
    eq_.n = static_cast<int>(spec_.coordinates.size());
    for (int i = 0; i < eq_.n; ++i) {
      const auto& c = spec_.coordinates[i];
      eq_.q.push_back(g_.add_variable(c.name, VariableKind::coordinate, i));
      eq_.qd.push_back(g_.add_variable(c.name + "_dot", VariableKind::rate, i));
      eq_.qdd.push_back(g_.add_variable(c.name + "_ddot", VariableKind::acceleration, i));
      table_[c.name] = eq_.q.back();
      table_[c.name + "_dot"] = eq_.qd.back();
      numeric_[eq_.q.back()] = c.initial;
      numeric_[eq_.qd.back()] = c.rate;
      numeric_[eq_.qdd.back()] = 0;
    }
    JacobianMethod method = jacobians_;
    if (method == JacobianMethod::by_size)
      method = eq_.n > difference_jacobian_threshold ? JacobianMethod::differences
               : eq_.n > tangent_jacobian_threshold  ? JacobianMethod::tangent
                                                     : JacobianMethod::symbolic;
    eq_.tangent_jacobians = method == JacobianMethod::tangent;
    eq_.difference_jacobians = method == JacobianMethod::differences;
    if (eq_.tangent_jacobians)
      for (int i = 0; i < eq_.n; ++i) {
        eq_.dq.push_back(g_.add_variable("tangent_" + spec_.coordinates[i].name, VariableKind::direction, i));
        eq_.dqd.push_back(g_.add_variable("tangent_" + spec_.coordinates[i].name + "_dot", VariableKind::direction_rate, i));
      }
    eq_.t = g_.add_variable("t", VariableKind::time, 0);
    table_["t"] = eq_.t;
    numeric_[eq_.t] = 0;
    for (size_t i = 0; i < spec_.inputs.size(); ++i) {
      eq_.u.push_back(g_.add_variable(spec_.inputs[i].text, VariableKind::input, int(i)));
      table_[spec_.inputs[i].text] = eq_.u.back();
      numeric_[eq_.u.back()] = 0;
    }
    for (size_t i = 0; i < spec_.parameters.size(); ++i) {
      eq_.p.push_back(g_.add_variable(spec_.parameters[i].name, VariableKind::parameter, int(i)));
      table_[spec_.parameters[i].name] = eq_.p.back();
      numeric_[eq_.p.back()] = spec_.parameters[i].value;
    }
    table_["pi"] = GiNaC::Pi;
  }

  ex parse(const Text& text, const std::string& what) {
    GiNaC::parser reader(table_, true);
    try {
      ex e = reader(text.text);
      return e;
    } catch (const std::exception& error) {
      std::string msg = error.what();
      fail(text.line, what + ": cannot read '" + text.text + "': " + msg);
    }
  }

  // Numeric value at the initial state with default parameters (for checks), if it has one.
  // A numeric failure of CLN (overflow, NaN) is a mistake at `line`.
  bool evaluate(const ex& e, double& value, int line) const {
    GiNaC::exmap values;
    for (const auto& [s, v] : numeric_) values[s] = v;
    ex x;
    try {
      x = GiNaC::evalf(e.subs(values));
    } catch (const std::exception& error) {
      fail(line, std::string("cannot evaluate this at the default parameters (") + error.what() +
                     "): a value too large?");
    }
    if (!GiNaC::is_a<GiNaC::numeric>(x) || !GiNaC::ex_to<GiNaC::numeric>(x).is_real()) return false;
    value = GiNaC::ex_to<GiNaC::numeric>(x).to_double();
    return true;
  }

  // ------------------------------------------------------------------ frames
  struct Elementary {
    char kind;  // 'x','y','z' rotation, 'd' displacement
    std::vector<ex> args;
  };

  static std::vector<std::string> split_top(const std::string& s, char sep) {
    std::vector<std::string> parts;
    int depth = 0;
    std::string cur;
    for (char c : s) {
      if (c == '(') ++depth;
      if (c == ')') --depth;
      if (c == sep && depth == 0) {
        parts.push_back(cur);
        cur.clear();
      } else {
        cur += c;
      }
    }
    parts.push_back(cur);
    return parts;
  }
  static std::string trim(const std::string& s) {
    size_t a = s.find_first_not_of(" \t\n\r"), b = s.find_last_not_of(" \t\n\r");
    return a == std::string::npos ? "" : s.substr(a, b - a + 1);
  }

  std::vector<Elementary> parse_chain(const FrameSpec& f) {
    std::vector<Elementary> chain;
    const std::string where = "frame '" + f.name + "'";
    const std::string body = trim(f.transform.text);
    if (body.empty() || body == "identity") return chain;
    int depth = 0;
    for (char c : body) {
      depth += c == '(' ? 1 : c == ')' ? -1 : 0;
      if (depth < 0) fail(f.transform.line, where + ": unbalanced parentheses in '" + body + "'");
    }
    if (depth != 0) fail(f.transform.line, where + ": unbalanced parentheses in '" + body + "'");
    for (const auto& raw : split_top(body, '*')) {
      const std::string factor = trim(raw);
      const size_t open = factor.find('(');
      if (open == std::string::npos || factor.back() != ')')
        fail(f.transform.line, where + ": '" + factor +
                                   "' is not an elementary transform (rotx(a), roty(a), rotz(a), "
                                   "disp(x, y, z))");
      const std::string name = trim(factor.substr(0, open));
      const std::string inside = factor.substr(open + 1, factor.size() - open - 2);
      std::vector<std::string> args = split_top(inside, ',');
      if (args.size() == 1 && trim(args[0]).empty()) args.clear();
      Elementary e;
      size_t expected;
      if (name == "rotx" || name == "roty" || name == "rotz") {
        e.kind = name[3];
        expected = 1;
      } else if (name == "disp") {
        e.kind = 'd';
        expected = 3;
      } else {
        fail(f.transform.line, where + ": unknown transform '" + name +
                                   "' (rotx, roty, rotz, disp)");
      }
      if (args.size() != expected)
        fail(f.transform.line, where + ": '" + name + "' takes " + std::to_string(expected) +
                                   (expected == 1 ? " argument" : " arguments") + ", got " +
                                   std::to_string(args.size()));
      for (const auto& a : args) e.args.push_back(parse({trim(a), f.transform.line}, where));
      chain.push_back(e);
    }
    return chain;
  }

  void resolve_frames() {
    std::map<std::string, const FrameSpec*> by_name;
    // Each beam element's end node is a frame placed from the element's first node (Eq. 6).
    beam_frames_.reserve(64);
    for (const auto& b : spec_.beams) {
      const std::string where = "beam '" + b.name + "'";
      std::string parent = b.frame;
      for (int e = 0; e < b.elements; ++e) {
        FrameSpec f;
        f.name = e + 1 == b.elements ? b.end_frame : b.name + "_node" + std::to_string(e + 2);
        f.parent = parent;
        f.line = b.line;
        std::vector<ex> u;
        for (int i = 0; i < 6; ++i) {
          const std::string& c = b.coordinates[6 * e + i];
          if (!table_.count(c) || coordinate_position(c) < 0)
            fail(b.line, where + " names coordinate '" + c + "', which is not in [[coordinates]]");
          u.push_back(table_[c]);
        }
        const ex Le = parse(b.length, where + " length") / b.elements;
        beam_rest_length_[f.name] = Le;
        beam_chains_[f.name] = {Elementary{'d', {Le + u[0], u[1], u[2]}}, Elementary{'x', {u[3]}},
                                Elementary{'y', {u[4]}}, Elementary{'z', {u[5]}}};
        beam_frames_.push_back(f);
        parent = f.name;
      }
    }
    for (const auto& f : beam_frames_) by_name[f.name] = &f;
    for (const auto& f : spec_.frames) {
      if (f.name == "ground") fail(f.line, "'ground' is the fixed frame and cannot be redefined");
      if (by_name.count(f.name))
        fail(f.line, "frame '" + f.name + "' is already defined on line " +
                         std::to_string(by_name[f.name]->line));
      by_name[f.name] = &f;
    }
    FrameKinematics ground;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) ground.R[i][j] = i == j ? 1 : 0;
      ground.p[i] = 0;
      ground.w[i] = 0;
    }
    frames_["ground"] = ground;
    std::map<std::string, int> state;  // 1 visiting, 2 done
    std::function<void(const FrameSpec&)> visit = [&](const FrameSpec& f) {
      if (state[f.name] == 2) return;
      if (state[f.name] == 1) fail(f.line, "frame '" + f.name + "' is its own ancestor (a cycle of parents)");
      state[f.name] = 1;
      if (f.parent != "ground") {
        auto it = by_name.find(f.parent);
        if (it == by_name.end())
          fail(f.line, "frame '" + f.name + "' has parent '" + f.parent + "', which is not defined");
        visit(*it->second);
      }
      chains_[f.name] = beam_chains_.count(f.name) ? beam_chains_[f.name] : parse_chain(f);
      frames_[f.name] = build_frame(f.name, frames_.at(f.parent), chains_[f.name]);
      frame_order_.push_back(f.name);
      parent_[f.name] = f.parent;
      state[f.name] = 2;
    };
    for (const auto& f : beam_frames_) visit(f);
    for (const auto& f : spec_.frames) visit(f);
  }

  int coordinate_position(const std::string& name) const {
    for (int i = 0; i < eq_.n; ++i)
      if (spec_.coordinates[i].name == name) return i;
    return -1;
  }

  // The rotation matrix of an elementary rotation (rotx/roty/rotz) and its angle, as graph nodes.
  Mat3 elementary_rotation(const Elementary& e, const std::string& tag, ex& angle) {
    const int a = e.kind - 'x';
    angle = g_.define(e.args[0], "angle_" + tag);
    // Trig named after the angle when it is a coordinate (cos_q0), else after the frame.
    const std::string angle_name = GiNaC::is_a<GiNaC::symbol>(angle) ? g_.name_of(angle) : tag;
    const ex c = g_.define(GiNaC::cos(angle), "cos_" + angle_name);
    const ex sn = g_.define(GiNaC::sin(angle), "sin_" + angle_name);
    Mat3 Re;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Re[i][j] = i == j ? 1 : 0;
    const int b = (a + 1) % 3, cc = (a + 2) % 3;
    Re[b][b] = c;
    Re[cc][cc] = c;
    Re[b][cc] = -sn;
    Re[cc][b] = sn;
    return Re;
  }

  FrameKinematics build_frame(const std::string& name, FrameKinematics k,
                              const std::vector<Elementary>& chain) {
    for (size_t s = 0; s < chain.size(); ++s) {
      const bool last = s + 1 == chain.size();
      const std::string tag = last ? name : name + "_" + std::to_string(s + 1);
      const Elementary& e = chain[s];
      if (e.kind == 'd') {
        for (int i = 0; i < 3; ++i)
          k.p[i] = g_.define(k.p[i] + k.R[i][0] * e.args[0] + k.R[i][1] * e.args[1] +
                                 k.R[i][2] * e.args[2],
                             "p_" + tag + "_" + axis_name[i]);
        continue;
      }
      const int a = e.kind - 'x';
      ex angle;
      const Mat3 Re = elementary_rotation(e, tag, angle);
      Mat3 R;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          R[i][j] = g_.define(k.R[i][0] * Re[0][j] + k.R[i][1] * Re[1][j] + k.R[i][2] * Re[2][j],
                              "R_" + tag + "_" + std::to_string(i) + std::to_string(j));
      k.R = R;
      const ex rate = g_.time_derivative(angle);
      Vec3 w;
      for (int i = 0; i < 3; ++i)
        w[i] = g_.define(Re[0][i] * k.w[0] + Re[1][i] * k.w[1] + Re[2][i] * k.w[2] +
                             (i == a ? rate : ex(0)),
                         "w_" + tag + "_" + axis_name[i]);
      k.w = w;
    }
    return k;
  }

  const FrameKinematics& frame(const std::string& name, int line, const std::string& who) {
    auto it = frames_.find(name);
    if (it == frames_.end()) fail(line, who + " names frame '" + name + "', which is not defined");
    return it->second;
  }

  // ------------------------------------------------------------------ checks
  void check_bodies() {
    std::set<std::string> names;
    for (const auto& b : spec_.bodies) {
      const std::string who = "body '" + b.name + "'";
      if (!names.insert(b.name).second) fail(b.line, who + " is defined twice");
      frame(b.frame, b.line, who);
    }
  }

  // Quantities of the parameters alone that the structure constrains, checked here at the
  // defaults and carried into the generated code for the values of a run.
  bool parameter_only(const ex& e) const {
    for (const auto& s : {&eq_.q, &eq_.qd, &eq_.u})
      for (const auto& x : *s)
        if (e.has(x)) return false;
    return !e.has(eq_.t);
  }
  void add_check(ParameterCheck::Kind kind, const std::string& what, int line, const std::vector<ex>& values) {
    for (const auto& v : values)
      if (!parameter_only(v)) return;
    ParameterCheck c{kind, what + " (" + std::filesystem::path(spec_.file).filename().string() + ":" +
                               std::to_string(line) + ")",
                     line, values, {}};
    std::string names;
    for (size_t i = 0; i < eq_.p.size(); ++i) {
      bool uses = false;
      for (const auto& v : values) uses = uses || v.has(eq_.p[i]);
      if (!uses) continue;
      c.parameters.push_back(int(i));
      names += (names.empty() ? "" : ", ") + spec_.parameters[i].name + " = " +
               std::to_string(spec_.parameters[i].value) + " (line " + std::to_string(spec_.parameters[i].line) + ")";
    }
    double v[6];
    for (size_t i = 0; i < values.size(); ++i) {
      if (!evaluate(values[i], v[i], line)) return;  // not a real number: left to the runtime's evaluation
    }
    const std::string too_large = check_magnitude(kind, v);  // an error for every kind
    const std::string wrong = too_large.empty() ? check_violation(kind, v, v) : too_large;
    if (!wrong.empty()) {
      const std::string text = what + " = " + check_values_text(kind, v) + " " + wrong +
                               (names.empty() ? "" : " (from " + names + ")");
      if (too_large.empty() && kind == ParameterCheck::direction)
        std::fprintf(stderr, "warning: %s:%d: %s\n", spec_.file.c_str(), line, text.c_str());
      else
        fail(line, text);
    }
    if (!c.parameters.empty()) eq_.checks.push_back(c);
  }
  // The text of an expression with sums' and products' operands sorted (for names in messages that
  // must not depend on GiNaC's run-dependent operand order).
  static std::string canonical_text(const ex& e) {
    if (GiNaC::is_a<GiNaC::add>(e) || GiNaC::is_a<GiNaC::mul>(e)) {
      std::vector<std::string> parts;
      for (size_t i = 0; i < e.nops(); ++i) {
        const std::string t = canonical_text(e.op(i));
        parts.push_back(GiNaC::is_a<GiNaC::add>(e.op(i)) ? "(" + t + ")" : t);
      }
      std::sort(parts.begin(), parts.end());
      std::string s;
      for (const auto& p : parts) s += (s.empty() ? "" : GiNaC::is_a<GiNaC::add>(e) ? "+" : "*") + p;
      return s;
    }
    if (GiNaC::is_a<GiNaC::power>(e)) return "(" + canonical_text(e.op(0)) + ")^(" + canonical_text(e.op(1)) + ")";
    std::ostringstream text;
    text << e;
    return text.str();
  }
  // A product as a user writes it, numerator / denominator, factors sorted (run-independent): Km*N/Ra.
  static std::string readable_text(const ex& e) {
    if (!GiNaC::is_a<GiNaC::mul>(e) && !(GiNaC::is_a<GiNaC::power>(e) && GiNaC::is_a<GiNaC::numeric>(e.op(1))))
      return canonical_text(e);
    std::vector<std::string> num, den;
    std::string sign;
    auto factor = [&](const ex& f) {
      if (GiNaC::is_a<GiNaC::numeric>(f)) {
        const GiNaC::numeric x = GiNaC::ex_to<GiNaC::numeric>(f);
        if (x.is_negative()) sign = sign.empty() ? "-" : "";
        if (!GiNaC::abs(x).is_equal(1)) num.push_back(canonical_text(GiNaC::abs(x)));
        return;
      }
      if (GiNaC::is_a<GiNaC::power>(f) && GiNaC::is_a<GiNaC::numeric>(f.op(1))) {
        const GiNaC::numeric x = GiNaC::ex_to<GiNaC::numeric>(f.op(1));
        const std::string base = GiNaC::is_a<GiNaC::symbol>(f.op(0)) ? canonical_text(f.op(0)) : "(" + canonical_text(f.op(0)) + ")";
        const GiNaC::numeric a = GiNaC::abs(x);
        const std::string text = a.is_equal(1) ? base : base + "^" + canonical_text(a);
        (x.is_negative() ? den : num).push_back(text);
        return;
      }
      num.push_back(GiNaC::is_a<GiNaC::add>(f) ? "(" + canonical_text(f) + ")" : canonical_text(f));
    };
    if (GiNaC::is_a<GiNaC::mul>(e))
      for (size_t i = 0; i < e.nops(); ++i) factor(e.op(i));
    else
      factor(e);
    std::sort(num.begin(), num.end());
    std::sort(den.begin(), den.end());
    auto join = [](const std::vector<std::string>& v) {
      std::string s;
      for (const auto& x : v) s += (s.empty() ? "" : "*") + x;
      return s;
    };
    std::string text = sign + (num.empty() ? "1" : join(num));
    if (!den.empty()) text += "/" + (den.size() == 1 ? den[0] : "(" + join(den) + ")");
    return text;
  }
  // Parameter-only denominators of e (a motor's Ra in Km*(U - Kb*q_dot)/Ra), by their text (GiNaC's
  // operand order may differ between runs; the generated code must not).
  void find_denominators(const ex& e, std::map<std::string, ex>& found) const {
    if (GiNaC::is_a<GiNaC::power>(e) && GiNaC::is_a<GiNaC::numeric>(e.op(1)) &&
        GiNaC::ex_to<GiNaC::numeric>(e.op(1)).is_negative() && parameter_only(e.op(0)) &&
        !GiNaC::is_a<GiNaC::numeric>(e.op(0))) {
      found.emplace(canonical_text(e.op(0)), e.op(0));
    }
    for (size_t i = 0; i < e.nops(); ++i) find_denominators(e.op(i), found);
  }
  void add_denominator_checks(const ex& e, const std::string& what, int line, std::set<std::string>& seen) {
    std::map<std::string, ex> found;
    find_denominators(e, found);
    for (const auto& [text, d] : found)
      if (seen.insert(text).second) add_check(ParameterCheck::nonzero, "the denominator " + text + " of " + what, line, {d});
  }
  void collect_parameter_checks() {
    std::set<std::string> seen;
    auto denominators = [&](const Text& t, const std::string& what) {
      if (!t.text.empty()) add_denominator_checks(parse(t, what), what, t.line, seen);
    };
    for (const auto& b : spec_.bodies) {
      const std::string who = "body '" + b.name + "'";
      // 0 is a body of inertia alone (a rotor whose mass is counted in its link): M's positive
      // definiteness is checked as a whole (check_mass_matrix)
      add_check(ParameterCheck::nonnegative, who + " mass", b.mass.line, {parse(b.mass, who)});
      std::vector<ex> I;
      for (const auto& x : b.inertia) I.push_back(parse(x, who));
      add_check(ParameterCheck::inertia, who + " inertia", b.inertia[0].line, I);
      denominators(b.mass, who + " mass");
      for (const auto& x : b.inertia) denominators(x, who + " inertia");
    }
    for (const auto& c : spec_.coordinates) {
      const std::string who = "coordinate '" + c.name + "' armature";
      if (!parameter_only(parse(c.armature, who)))
        fail(c.armature.line, who + " '" + c.armature.text + "' must be an expression of the parameters (kg m^2, kg for a translation)");
      add_check(ParameterCheck::nonnegative, who, c.armature.line, {parse(c.armature, who)});
      denominators(c.armature, who);
    }
    for (const auto& b : spec_.beams) {
      const std::string who = "beam '" + b.name + "'";
      const std::pair<const char*, const Text*> positive[] = {
          {"length", &b.length}, {"area", &b.area},   {"young", &b.young}, {"shear", &b.shear},
          {"density", &b.density}, {"iyy", &b.iyy}, {"izz", &b.izz},     {"torsion", &b.torsion}};
      for (const auto& [key, text] : positive) {
        add_check(ParameterCheck::positive, who + " " + key, text->line, {parse(*text, who)});
        denominators(*text, who + " " + key);
      }
      add_check(ParameterCheck::nonnegative, who + " rayleigh_mass", b.rayleigh_mass.line, {parse(b.rayleigh_mass, who)});
      add_check(ParameterCheck::nonnegative, who + " rayleigh_stiffness", b.rayleigh_stiffness.line,
                {parse(b.rayleigh_stiffness, who)});
    }
    for (const auto& e : spec_.efforts) {
      const std::string who = "the effort at line " + std::to_string(e.line);
      if (e.kind == EffortSpec::spring_damper) {
        add_check(ParameterCheck::nonnegative, "the stiffness of " + who, e.stiffness.line, {parse(e.stiffness, who)});
        add_check(ParameterCheck::nonnegative, "the damping of " + who, e.damping.line, {parse(e.damping, who)});
      }
      for (const Text* t : {&e.value, &e.stiffness, &e.damping, &e.rest_length}) denominators(*t, who);
      for (const auto* v : {&e.axis, &e.point, &e.other_point, &e.force, &e.direction})
        for (const auto& t : *v) denominators(t, who);
    }
    effort_coefficient_checks();  // after the denominators: a zero Ra is told as such, not as an infinite gain
    for (const auto& f : spec_.frames)
      for (const auto& e : chains_[f.name]) {
        for (const auto& a : e.args) add_denominator_checks(a, "frame '" + f.name + "'", f.line, seen);
        // a length of the parameters used as a displacement: its sign is a direction
        if (e.kind == 'd' && !beam_chains_.count(f.name))
          for (size_t i = 0; i < e.args.size(); ++i)
            if (!GiNaC::is_a<GiNaC::numeric>(e.args[i]) && parameter_only(e.args[i]))
              add_check(ParameterCheck::direction,
                        "frame '" + f.name + "' " + std::string(1, "xyz"[i]) + " displacement " + canonical_text(e.args[i]),
                        f.line, {e.args[i]});
      }
  }

  // A motor written as an effort, Km N (U - Kb N q_dot) / Ra: its input's coefficient (Km N / Ra)
  // may not vanish or change sign (the input would drive nothing, or the other way); each term of
  // the coefficient of a rate or a coordinate (a damping, a stiffness) keeps the defaults' sign
  // (the other sign is an energy source) and may be 0 (no friction is an idealization), except a
  // term sharing a parameter with the input's coefficient (the back-EMF Km Kb N^2 / Ra: a motor
  // with a torque constant has one, Kb = Km in SI units), which may not be 0 either.
  void effort_coefficient_checks() {
    std::set<std::string> seen;
    for (const auto& e : spec_.efforts) {
      if (e.kind != EffortSpec::generalized_force && e.kind != EffortSpec::torque) continue;
      const std::string who = "the effort at line " + std::to_string(e.line);
      const ex value = parse(e.value, who);
      std::set<int> gain_parameters;
      for (size_t k = 0; k < eq_.u.size(); ++k) {
        const ex c = value.diff(eq_.u[k]).expand();
        if (c.is_zero() || GiNaC::is_a<GiNaC::numeric>(c) || !parameter_only(c)) continue;
        for (size_t i = 0; i < eq_.p.size(); ++i)
          if (c.has(eq_.p[i])) gain_parameters.insert(int(i));
        if (seen.insert("gain " + readable_text(c)).second)
          add_check(ParameterCheck::gain, "the gain " + readable_text(c) + " of input '" + spec_.inputs[k].text + "' in " + who,
                    e.value.line, {c});
      }
      for (int j = 0; j < eq_.n; ++j)
        for (const bool rate : {true, false}) {
          const ex c = value.diff(rate ? eq_.qd[size_t(j)] : eq_.q[size_t(j)]).expand();
          if (c.is_zero() || GiNaC::is_a<GiNaC::numeric>(c) || !parameter_only(c)) continue;
          std::vector<ex> terms;
          if (GiNaC::is_a<GiNaC::add>(c))
            for (size_t i = 0; i < c.nops(); ++i) terms.push_back(c.op(i));
          else
            terms.push_back(c);
          // in a run-independent order (GiNaC's operand order follows hash values)
          std::sort(terms.begin(), terms.end(),
                    [](const ex& a, const ex& b) { return readable_text(a) < readable_text(b); });
          for (const ex& term : terms) {
            if (GiNaC::is_a<GiNaC::numeric>(term)) continue;
            bool motor = false;
            for (int i : gain_parameters) motor = motor || (rate && term.has(eq_.p[size_t(i)]));
            const std::string text = readable_text(term);
            if (!seen.insert((motor ? "emf " : "term ") + text).second) continue;
            const std::string what = std::string(motor ? "the back-EMF damping " : rate ? "the damping term " : "the stiffness term ") +
                                     text + " of " + spec_.coordinates[size_t(j)].name + (rate ? "_dot" : "") + " in " + who;
            add_check(motor ? ParameterCheck::gain : ParameterCheck::sign, what, e.value.line, {term});
          }
        }
    }
  }

  // M positive definite, checked numerically at the default parameters: at the initial state and
  // at 4 states about it (the rigid coordinates moved by up to 1 rad or 1 m, pseudo-random but the
  // same on every run; beam coordinates stay, their deformations being small). A structural test
  // would have to follow every body's inertia through the kinematics; the numbers do that, and a
  // singular M at an isolated pose (a gimbal lock) is missed by the samples, not refused by them.
  void check_mass_matrix() {
    const int n = eq_.n;
    std::vector<double> variable_value(g_.variables().size(), 0.0);
    for (size_t v = 0; v < g_.variables().size(); ++v) {
      const auto it = numeric_.find(g_.variables()[v].symbol);
      if (it != numeric_.end()) variable_value[v] = it->second;
    }
    std::set<std::string> beam_coordinates;
    for (const auto& b : spec_.beams) beam_coordinates.insert(b.coordinates.begin(), b.coordinates.end());
    NumericEvaluator values(g_, eq_.mass_matrix);
    std::vector<double> M(size_t(n) * n);
    uint64_t seed = 0x9e3779b97f4a7c15ULL;
    for (int sample = 0; sample < 5; ++sample) {
      for (int j = 0; j < n; ++j) {
        double q = spec_.coordinates[size_t(j)].initial;
        if (sample > 0 && !beam_coordinates.count(spec_.coordinates[size_t(j)].name)) {
          seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
          q += 2.0 * (double(seed >> 11) / 9007199254740992.0) - 1.0;
        }
        variable_value[size_t(g_.variable_of(eq_.q[size_t(j)]))] = q;
      }
      bool ok = values.evaluate(variable_value, M);
      for (double x : M) ok = ok && std::isfinite(x);
      if (!ok) return;  // an expression this evaluator does not know, or no number: left to the runtime's check
      bool zero = false;
      const int j = singular_coordinate(M.data(), n, zero);
      if (j < 0) continue;
      std::string at = "at the initial state";
      if (sample > 0) {
        at = "at the sampled state (";
        for (int k = 0; k < std::min(n, 8); ++k) {
          char buf[48];
          std::snprintf(buf, sizeof buf, "%s%s = %.4g", k ? ", " : "", spec_.coordinates[size_t(k)].name.c_str(),
                        variable_value[size_t(g_.variable_of(eq_.q[size_t(k)]))]);
          at += buf;
        }
        at += n > 8 ? ", ...)" : ")";
      }
      const std::string& name = spec_.coordinates[size_t(j)].name;
      fail(spec_.coordinates[size_t(j)].line,
           "the mass matrix is singular " + at + ": " +
               (zero ? "coordinate '" + name + "' moves no mass or inertia"
                     : "coordinate '" + name + "' moves no inertia that the coordinates before it do not") +
               " (a body of mass 0, or an inertia about another axis?): give the bodies it moves a mass or an "
               "inertia about its axis, or the coordinate an armature");
    }
  }

  void check_coordinate_use() {
    std::vector<ex> used;
    for (const auto& [name, chain] : chains_)
      for (const auto& e : chain)
        for (const auto& a : e.args) used.push_back(a);
    for (const auto& e : spec_.efforts)
      for (const Text* t : {&e.value, &e.stiffness, &e.damping, &e.rest_length})
        if (!t->text.empty()) used.push_back(parse(*t, "effort"));
    for (int i = 0; i < eq_.n; ++i) {
      bool found = false;
      for (const auto& e : used) found = found || e.has(eq_.q[i]);
      if (!found)
        fail(spec_.coordinates[i].line, "coordinate '" + spec_.coordinates[i].name +
                                            "' is used by no frame transform or effort");
    }
  }

  // ------------------------------------------------------------------ dynamics
  Vec3 vec(const std::array<Text, 3>& t, const std::string& what) {
    return {parse(t[0], what), parse(t[1], what), parse(t[2], what)};
  }
  Vec3 point_in_ground(const FrameKinematics& k, const Vec3& r, const std::string& tag) {
    Vec3 x;
    for (int i = 0; i < 3; ++i)
      x[i] = g_.define(k.p[i] + k.R[i][0] * r[0] + k.R[i][1] * r[1] + k.R[i][2] * r[2],
                       tag + "_" + axis_name[i]);
    return x;
  }
  // Partial velocities: d x / d q_j.
  std::vector<Vec3> partials(const Vec3& x, const std::string& tag) {
    std::vector<Vec3> d(eq_.n);
    for (int j = 0; j < eq_.n; ++j)
      for (int i = 0; i < 3; ++i)
        d[j][i] = g_.define(g_.derivative(x[i], eq_.q[j]),
                            "d" + tag + "_" + axis_name[i] + "_d" + spec_.coordinates[j].name);
    return d;
  }
  // Partial angular velocities: d w / d qd_j.
  std::vector<Vec3> angular_partials(const Vec3& w, const std::string& tag) {
    std::vector<Vec3> th(eq_.n);
    for (int j = 0; j < eq_.n; ++j)
      for (int i = 0; i < 3; ++i)
        th[j][i] = g_.define(g_.derivative(w[i], eq_.qd[j]),
                             "th" + tag + "_" + axis_name[i] + "_d" + spec_.coordinates[j].name);
    return th;
  }
  Vec3 time_derivative(const Vec3& x, const std::string& tag) {
    Vec3 v;
    for (int i = 0; i < 3; ++i) v[i] = g_.define(g_.time_derivative(x[i]), tag + "_" + axis_name[i]);
    return v;
  }

  void bodies() {
    mass_.assign(eq_.n * eq_.n, ex(0));
    force_.assign(eq_.n, ex(0));
    kinetic_ = 0;
    potential_ = 0;
    gravity_ = vec(spec_.gravity, "gravity");
    for (const auto& b : spec_.bodies) {
      const std::string who = "body '" + b.name + "'";
      const FrameKinematics& k = frames_.at(b.frame);
      const ex m = g_.define(parse(b.mass, who), "m_" + b.name);
      ex I[6];
      for (int i = 0; i < 6; ++i) I[i] = parse(b.inertia[i], who);
      const Mat3 Phi = {{{I[0], I[3], I[4]}, {I[3], I[1], I[5]}, {I[4], I[5], I[2]}}};
      const Vec3 com = vec(b.com, who + " com");
      const Vec3 xG = point_in_ground(k, com, "xG_" + b.name);
      const std::vector<Vec3> d = partials(xG, "xG_" + b.name);
      const Vec3 v = time_derivative(xG, "vG_" + b.name);
      const Vec3 a_bias = time_derivative(v, "aG_bias_" + b.name);
      const std::vector<Vec3> th = angular_partials(k.w, "w_" + b.name);
      const Vec3 wdot_bias = time_derivative(k.w, "wdot_bias_" + b.name);
      Vec3 Phi_w, F_eff, M_eff;
      for (int i = 0; i < 3; ++i)
        Phi_w[i] = g_.define(Phi[i][0] * k.w[0] + Phi[i][1] * k.w[1] + Phi[i][2] * k.w[2],
                             "H_" + b.name + "_" + axis_name[i]);
      for (int i = 0; i < 3; ++i) {
        const int j = (i + 1) % 3, l = (i + 2) % 3;
        F_eff[i] = g_.define(m * (gravity_[i] - a_bias[i]), "F_" + b.name + "_" + axis_name[i]);
        M_eff[i] = g_.define(-(Phi[i][0] * wdot_bias[0] + Phi[i][1] * wdot_bias[1] +
                               Phi[i][2] * wdot_bias[2]) -
                                 (k.w[j] * Phi_w[l] - k.w[l] * Phi_w[j]),
                             "T_" + b.name + "_" + axis_name[i]);
      }
      std::vector<Vec3> Phi_th(eq_.n);
      for (int j = 0; j < eq_.n; ++j)
        for (int i = 0; i < 3; ++i)
          Phi_th[j][i] = g_.define(Phi[i][0] * th[j][0] + Phi[i][1] * th[j][1] + Phi[i][2] * th[j][2],
                                   "Hth_" + b.name + "_" + axis_name[i] + "_d" + spec_.coordinates[j].name);
      for (int j = 0; j < eq_.n; ++j) {
        force_[j] += dot(d[j], F_eff) + dot(th[j], M_eff);
        for (int l = j; l < eq_.n; ++l) mass_[j + eq_.n * l] += m * dot(d[j], d[l]) + dot(th[j], Phi_th[l]);
      }
      kinetic_ += m * dot(v, v) / 2 + dot(k.w, Phi_w) / 2;
      potential_ -= m * dot(gravity_, xG);
    }
  }

  static ex dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

  struct BeamTerms {
    BeamSection<ex> sec;  // of one element
    ex Mb[12][12], Kb[12][12];
    ex alpha, beta;       // Rayleigh damping
  };
  // One element's matrices of a beam, as constant graph nodes.
  BeamTerms beam_terms(const BeamSpec& b) {
    const std::string where = "beam '" + b.name + "'";
    BeamTerms t{{parse(b.young, where), parse(b.shear, where), parse(b.density, where), parse(b.area, where),
                 parse(b.length, where) / b.elements, parse(b.iyy, where), parse(b.izz, where), parse(b.torsion, where)},
                {}, {}, parse(b.rayleigh_mass, where), parse(b.rayleigh_stiffness, where)};
    const BeamMatrix<ex> Mraw = beam_mass(t.sec, b.rotary_inertia ? BendingRotaryInertia::include
                                                                   : BendingRotaryInertia::exclude);
    const BeamMatrix<ex> Kraw = beam_stiffness(t.sec);
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 12; ++j) {
        t.Mb[i][j] = g_.define(Mraw[i][j], "Mb_" + b.name + "_" + std::to_string(i) + "_" + std::to_string(j));
        t.Kb[i][j] = g_.define(Kraw[i][j], "Kb_" + b.name + "_" + std::to_string(i) + "_" + std::to_string(j));
      }
    return t;
  }
  std::array<ex, 12> mass_times(const BeamTerms& t, const std::array<ex, 12>& x, const std::string& name) {
    std::array<ex, 12> y;
    for (int i = 0; i < 12; ++i) {
      ex sum = 0;
      for (int k = 0; k < 12; ++k)
        if (!t.Mb[i][k].is_zero() && !x[k].is_zero()) sum += t.Mb[i][k] * x[k];
      y[i] = g_.define(sum, name + "_" + std::to_string(i));
    }
    return y;
  }
  // Elastic forces and Rayleigh damping on the end node's six deformations (node 1 is the frame),
  // and their potential.
  void elastic_forces(const BeamTerms& t, const std::array<int, 6>& idx, const std::string& tag) {
    ex Vel = 0;
    for (int i = 0; i < 6; ++i) {
      ex elastic = 0, damping = 0;
      for (int m = 0; m < 6; ++m) {
        elastic += t.Kb[6 + i][6 + m] * eq_.q[idx[m]];
        damping += (t.alpha * t.Mb[6 + i][6 + m] + t.beta * t.Kb[6 + i][6 + m]) * eq_.qd[idx[m]];
      }
      const ex el = g_.define(elastic, "elastic_" + tag + "_" + std::to_string(i));
      Vel += eq_.q[idx[i]] * el / 2;
      force_[idx[i]] -= el + damping;
    }
    potential_ += Vel;
  }
  // Weight: the element's mass at its mean deformed position (consistent with the shape
  // functions), in the root node's axes.
  Vec3 mean_position(const BeamTerms& t, const std::array<int, 6>& idx) const {
    const ex Le = t.sec.L;
    return {Le / 2 + eq_.q[idx[0]] / 2, eq_.q[idx[1]] / 2 - Le * eq_.q[idx[5]] / 12,
            eq_.q[idx[2]] / 2 + Le * eq_.q[idx[4]] / 12};
  }
  // The weight's potential, added to the potential energy (zero without gravity).
  ex weight_potential(const BeamTerms& t, const FrameKinematics& root, const Vec3& mean, const std::string& tag) {
    const Vec3 xG = point_in_ground(root, mean, "xG_" + tag);
    const ex Vg = g_.define(-t.sec.rho * t.sec.A * t.sec.L * dot(gravity_, xG), "weight_potential_" + tag);
    potential_ += Vg;
    return Vg;
  }

  // A spring-damper's force on its first point in ground axes (the second point gets the
  // opposite), and its potential.
  Vec3 spring_damper_force(const EffortSpec& e, const std::string& tag, Vec3& delta) {
    const FrameKinematics& k1 = frame(e.frame, e.line, "spring_damper");
    const FrameKinematics& k2 = frame(e.other, e.line, "spring_damper");
    const Vec3 x1 = point_in_ground(k1, vec(e.point, "spring_damper point"), "x1_" + tag);
    const Vec3 x2 = point_in_ground(k2, vec(e.other_point, "spring_damper other_point"), "x2_" + tag);
    const ex k = parse(e.stiffness, "spring_damper stiffness");
    const ex c = parse(e.damping, "spring_damper damping");
    for (int i = 0; i < 3; ++i) delta[i] = g_.define(x1[i] - x2[i], "delta_" + tag + "_" + axis_name[i]);
    Vec3 F;
    if (e.has_direction) {
      const Vec3 dir = vec(e.direction, "spring_damper direction");
      const ex s = g_.define(dot(dir, delta) - parse(e.rest_length, "rest_length"), "stretch_" + tag);
      const ex sdot = g_.define(g_.time_derivative(s), "stretch_" + tag + "_dot");
      const ex tension = g_.define(-(k * s + c * sdot), "spring_force_" + tag);
      for (int i = 0; i < 3; ++i) F[i] = tension * dir[i];
      potential_ += k * s * s / 2;
    } else {
      const Vec3 ddot = time_derivative(delta, "delta_" + tag + "_dot");
      for (int i = 0; i < 3; ++i)
        F[i] = g_.define(-(k * delta[i] + c * ddot[i]), "spring_force_" + tag + "_" + axis_name[i]);
      potential_ += k * dot(delta, delta) / 2;
    }
    return F;
  }

  // Co-rotational beams (seed Eq. 2): T = 1/2 w' Mb w with w the nodal velocities projected in the
  // co-rotational frame; Lagrange's equations of that T, including the terms from the moving
  // projection frame, plus the elastic forces of the end-node deformations.
  void beams() {
    for (const auto& b : spec_.beams) {
      const std::string where = "beam '" + b.name + "'";
      const BeamTerms terms = beam_terms(b);
      const BeamSection<ex>& sec = terms.sec;
      std::string root = b.frame;
      for (int e = 0; e < b.elements; ++e) {
        const std::string node = e + 1 == b.elements ? b.end_frame : b.name + "_node" + std::to_string(e + 2);
        const std::string tag = b.name + (b.elements > 1 ? "_e" + std::to_string(e + 1) : "");
        const FrameKinematics& kr = frame(root, b.line, where);
        const FrameKinematics& ke = frames_.at(node);
        const Vec3 v1 = time_derivative(kr.p, "v_" + root), v2 = time_derivative(ke.p, "v_" + node);
        std::array<ex, 12> w;
        for (int i = 0; i < 3; ++i) {
          w[i] = g_.define(kr.R[0][i] * v1[0] + kr.R[1][i] * v1[1] + kr.R[2][i] * v1[2], "wb_" + tag + "_" + std::to_string(i));
          w[3 + i] = kr.w[i];
          w[6 + i] = g_.define(kr.R[0][i] * v2[0] + kr.R[1][i] * v2[1] + kr.R[2][i] * v2[2], "wb_" + tag + "_" + std::to_string(6 + i));
        }
        Mat3 Rrel;  // end node axes in the co-rotational frame
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            Rrel[i][j] = g_.define(kr.R[0][i] * ke.R[0][j] + kr.R[1][i] * ke.R[1][j] + kr.R[2][i] * ke.R[2][j],
                                   "Rrel_" + tag + "_" + std::to_string(i) + std::to_string(j));
        for (int i = 0; i < 3; ++i)
          w[9 + i] = g_.define(Rrel[i][0] * ke.w[0] + Rrel[i][1] * ke.w[1] + Rrel[i][2] * ke.w[2], "wb_" + tag + "_" + std::to_string(9 + i));
        const int n = eq_.n;
        std::vector<std::array<ex, 12>> W(n);
        std::vector<char> moves(n, 0);
        for (int j = 0; j < n; ++j)
          for (int k = 0; k < 12; ++k) {
            W[j][k] = g_.define(g_.derivative(w[k], eq_.qd[j]), "W_" + tag + "_" + std::to_string(k) + "_d" + spec_.coordinates[j].name);
            if (!W[j][k].is_zero()) moves[j] = 1;
          }
        auto times_mass = [&](const std::array<ex, 12>& x, const std::string& name) { return mass_times(terms, x, name); };
        const std::array<ex, 12> Mw = times_mass(w, "Mw_" + tag);
        std::array<ex, 12> wdot;
        for (int k = 0; k < 12; ++k) wdot[k] = g_.define(g_.time_derivative(w[k]), "wb_" + tag + "_" + std::to_string(k) + "_dot");
        const std::array<ex, 12> Mwdot = times_mass(wdot, "Mwdot_" + tag);
        std::vector<std::array<ex, 12>> MW(n);
        for (int l = 0; l < n; ++l)
          if (moves[l]) MW[l] = times_mass(W[l], "MW_" + tag + "_d" + spec_.coordinates[l].name);
        for (int j = 0; j < n; ++j) {
          if (!moves[j]) continue;
          ex fj = 0;
          for (int k = 0; k < 12; ++k) {
            if (W[j][k].is_zero() && !g_.depends_on(w[k], eq_.q[j])) continue;
            const ex gyro = g_.time_derivative(W[j][k]) - g_.derivative(w[k], eq_.q[j]);
            fj += W[j][k] * Mwdot[k] + gyro * Mw[k];
          }
          force_[j] -= g_.define(fj, "inertia_" + tag + "_" + spec_.coordinates[j].name);
          for (int l = j; l < n; ++l) {
            if (!moves[l]) continue;
            ex mjl = 0;
            for (int k = 0; k < 12; ++k) mjl += W[j][k] * MW[l][k];
            mass_[j + n * l] += mjl;
          }
        }
        ex T = 0;
        for (int k = 0; k < 12; ++k) T += w[k] * Mw[k];
        kinetic_ += T / 2;
        // Elastic forces and Rayleigh damping on the end node's six deformations (node 1 is the frame).
        std::array<int, 6> idx;
        for (int i = 0; i < 6; ++i) idx[i] = coordinate_position(b.coordinates[6 * e + i]);
        elastic_forces(terms, idx, tag);
        const Vec3 mean = mean_position(terms, idx);
        const ex Vg = weight_potential(terms, kr, mean, tag);
        if (!Vg.is_zero())
          for (int j = 0; j < n; ++j) force_[j] -= g_.derivative(Vg, eq_.q[j]);
        root = node;
      }
    }
  }

  // ================================================================== recursive formulation
  // Each frame of the tree is a body of a recursion (Featherstone's composite-rigid-body and
  // Newton–Euler passes, written symbolically): its twist (v, w) in its own axes from its
  // parent's, the wrench of everything it carries and the composite inertia of its subtree
  // carried back to the parent, f_j = sum over frames of S_kj . wrench_k with S_kj the frame's own
  // partial twist for coordinate j, and M from I_k S_kj carried up the ancestors. A beam element is
  // a body of its root node's frame: T = 1/2 w' Mb w with w linear in that frame's twist and the
  // element's six rates (Boltzmann–Hamel: Newton–Euler for the frame, Lagrange for the element's
  // own coordinates). Same equations as the body-by-body formulation, grown linearly with the
  // frames for f and with coordinates times depth for M.
  using Vec6 = std::array<ex, 6>;
  struct Link {
    std::string parent;
    Mat3 R;       // own axes in the parent's axes
    Vec3 r;       // own origin in the parent's axes
    Vec3 v, w;    // twist: origin velocity and angular velocity, own axes
    Vec3 vl, wl;  // the part from the frame's own transform (parent at rest)
    std::vector<std::pair<int, Vec6>> S;  // own partial twists (v then w) per coordinate
    Vec3 f, m;    // wrench on the subtree (applied minus inertial at qdd = 0), own axes, about origin
    Mat3 A, B, C; // composite inertia: (force, moment) = [A B; B' C] (vdot, wdot)
    bool has_gravity = false;
    Vec3 g;       // gravity in own axes
  };

  static Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  }
  Vec3 define3(const Vec3& x, const std::string& tag) {
    Vec3 y;
    for (int i = 0; i < 3; ++i) y[i] = g_.define(x[i], tag + "_" + axis_name[i]);
    return y;
  }
  static Vec3 times(const Mat3& M, const Vec3& x) {
    Vec3 y;
    for (int i = 0; i < 3; ++i) y[i] = M[i][0] * x[0] + M[i][1] * x[1] + M[i][2] * x[2];
    return y;
  }
  static Vec3 times_transposed(const Mat3& M, const Vec3& x) {
    Vec3 y;
    for (int i = 0; i < 3; ++i) y[i] = M[0][i] * x[0] + M[1][i] * x[1] + M[2][i] * x[2];
    return y;
  }
  static Mat3 zero3() {
    Mat3 z;
    for (auto& row : z)
      for (auto& e : row) e = 0;
    return z;
  }
  static Mat3 skew(const Vec3& c) { return {{{0, -c[2], c[1]}, {c[2], 0, -c[0]}, {-c[1], c[0], 0}}}; }
  static Mat3 mul(const Mat3& a, const Mat3& b) {
    Mat3 c;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
    return c;
  }
  static Mat3 transposed(const Mat3& a) {
    Mat3 t;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) t[i][j] = a[j][i];
    return t;
  }
  Mat3 define33(const Mat3& a, const std::string& tag, bool symmetric) {
    Mat3 d;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        if (symmetric && j < i) {
          d[i][j] = d[j][i];
          continue;
        }
        d[i][j] = g_.define(a[i][j], tag + "_" + std::to_string(i) + std::to_string(j));
      }
    return d;
  }

  // Beams whose coordinates move their own element's end node only: the recursion applies.
  bool recursion_applies() const {
    std::map<std::string, std::string> owner;  // beam coordinate -> its end frame
    for (const auto& b : spec_.beams)
      for (int e = 0; e < b.elements; ++e) {
        const std::string node = e + 1 == b.elements ? b.end_frame : b.name + "_node" + std::to_string(e + 2);
        for (int i = 0; i < 6; ++i)
          if (!owner.emplace(b.coordinates[6 * e + i], node).second) return false;
      }
    for (const auto& [name, chain] : chains_)
      for (const auto& el : chain)
        for (const auto& a : el.args)
          for (const auto& [c, node] : owner)
            if (node != name && a.has(table_.at(c))) return false;
    return true;
  }

  void build_links() {
    Link ground;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) ground.R[i][j] = i == j ? 1 : 0;
      ground.r[i] = ground.v[i] = ground.w[i] = ground.vl[i] = ground.wl[i] = 0;
      ground.g[i] = gravity_[i];
    }
    ground.has_gravity = true;
    links_["ground"] = ground;
    for (const auto& name : frame_order_) {
      Link L;
      L.parent = parent_.at(name);
      const Link& P = links_.at(L.parent);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) L.R[i][j] = i == j ? 1 : 0;
      L.r = {0, 0, 0};
      L.v = P.v;
      L.w = P.w;
      L.vl = L.wl = {0, 0, 0};
      const auto& chain = chains_.at(name);
      for (size_t s = 0; s < chain.size(); ++s) {
        const std::string tag = chain.size() == 1 || s + 1 == chain.size() ? name : name + "_" + std::to_string(s + 1);
        const Elementary& e = chain[s];
        if (e.kind == 'd') {
          const Vec3 d = {e.args[0], e.args[1], e.args[2]};
          Vec3 dd;
          for (int i = 0; i < 3; ++i) dd[i] = g_.time_derivative(d[i]);
          const Vec3 Rd = times(L.R, d);
          const Vec3 wd = cross(L.w, d), wld = cross(L.wl, d);
          Vec3 r, v, vl;
          for (int i = 0; i < 3; ++i) {
            r[i] = L.r[i] + Rd[i];
            v[i] = L.v[i] + wd[i] + dd[i];
            vl[i] = L.vl[i] + wld[i] + dd[i];
          }
          L.r = define3(r, "r_" + tag);
          L.v = define3(v, "v_" + tag);
          L.vl = define3(vl, "vrel_" + tag);
          continue;
        }
        const int a = e.kind - 'x';
        ex angle;
        const Mat3 Re = elementary_rotation(e, tag, angle);
        L.R = define33(mul(L.R, Re), "Rrel_" + tag, false);
        const ex rate = g_.time_derivative(angle);
        Vec3 w = times_transposed(Re, L.w), wl = times_transposed(Re, L.wl);
        w[a] += rate;
        wl[a] += rate;
        L.v = define3(times_transposed(Re, L.v), "v_" + tag);
        L.vl = define3(times_transposed(Re, L.vl), "vrel_" + tag);
        L.w = define3(w, "w_" + tag);
        L.wl = define3(wl, "wrel_" + tag);
      }
      for (int j = 0; j < eq_.n; ++j) {
        Vec6 s;
        bool any = false;
        for (int i = 0; i < 3; ++i) {
          s[i] = g_.define(g_.derivative(L.vl[i], eq_.qd[j]), "S_" + name + "_v" + axis_name[i] + "_d" + spec_.coordinates[j].name);
          s[3 + i] = g_.define(g_.derivative(L.wl[i], eq_.qd[j]), "S_" + name + "_w" + axis_name[i] + "_d" + spec_.coordinates[j].name);
        }
        for (const auto& x : s) any = any || !x.is_zero();
        if (any) L.S.emplace_back(j, s);
      }
      L.f = L.m = {0, 0, 0};
      L.A = L.B = L.C = zero3();
      links_[name] = L;
    }
  }

  const Vec3& gravity_in(const std::string& name) {
    Link& L = links_.at(name);
    if (!L.has_gravity) {
      const Vec3 gp = gravity_in(L.parent);
      L.g = define3(times_transposed(L.R, gp), "g_" + name);
      L.has_gravity = true;
    }
    return L.g;
  }
  // A ground vector in a frame's axes, down the chain of relative rotations.
  Vec3 in_frame(const std::string& name, const Vec3& x, const std::string& tag) {
    if (name == "ground") return x;
    const Link& L = links_.at(name);
    return define3(times_transposed(L.R, in_frame(L.parent, x, tag)), tag + "_in_" + name);
  }
  void add_force(const std::string& frame, const Vec3& point, const Vec3& F) {
    if (frame == "ground") return;
    Link& L = links_.at(frame);
    const Vec3 moment = cross(point, F);
    for (int i = 0; i < 3; ++i) {
      L.f[i] += F[i];
      L.m[i] += moment[i];
    }
  }
  void add_mass(int j, int l, const ex& e) { mass_[std::min(j, l) + eq_.n * std::max(j, l)] += e; }
  static ex dot6(const Vec6& s, const Vec3& f, const Vec3& m) {
    return s[0] * f[0] + s[1] * f[1] + s[2] * f[2] + s[3] * m[0] + s[4] * m[1] + s[5] * m[2];
  }
  // A wrench carried from a frame to its parent (own axes -> parent's axes, about its origin).
  void to_parent(const Link& L, Vec3& f, Vec3& m, const std::string& tag) {
    const Vec3 fp = define3(times(L.R, f), tag + "_f");
    const Vec3 Rm = times(L.R, m), rf = cross(L.r, fp);
    Vec3 mp;
    for (int i = 0; i < 3; ++i) mp[i] = Rm[i] + rf[i];
    f = fp;
    m = define3(mp, tag + "_m");
  }
  // M entries of a wrench caused by a unit acceleration of coordinate `l` at frame `from`: its
  // projections on the partial twists of `from` (own ones when `own`) and of every ancestor.
  // (same_frame: pairs of `from`'s own coordinates once each; else `from` is an ancestor too).
  void spread_mass(const std::string& from, int l, Vec3 f, Vec3 m, bool same_frame, const std::string& tag) {
    std::string k = from;
    bool first = true;
    int step = 0;
    while (k != "ground") {
      const Link& L = links_.at(k);
      for (const auto& [j, s] : L.S) {
        if (first && same_frame && j > l) continue;
        ex e = dot6(s, f, m);
        if (!(first && same_frame) && j == l) e = 2 * e;  // a coordinate moving two frames of one path
        add_mass(j, l, e);
      }
      if (L.parent == "ground") break;
      to_parent(L, f, m, tag + "_" + std::to_string(++step));
      first = false;
      k = L.parent;
    }
  }

  void recursive_bodies() {
    for (const auto& b : spec_.bodies) {
      const std::string who = "body '" + b.name + "'";
      const FrameKinematics& k = frames_.at(b.frame);
      const ex m = g_.define(parse(b.mass, who), "m_" + b.name);
      ex I[6];
      for (int i = 0; i < 6; ++i) I[i] = parse(b.inertia[i], who);
      const Mat3 Phi = {{{I[0], I[3], I[4]}, {I[3], I[1], I[5]}, {I[4], I[5], I[2]}}};
      const Vec3 c = vec(b.com, who + " com");
      potential_ -= m * dot(gravity_, point_in_ground(k, c, "xG_" + b.name));
      if (b.frame == "ground") continue;
      Link& L = links_.at(b.frame);
      const Vec3 vc = define3(add(L.v, cross(L.w, c)), "vG_" + b.name);
      Vec3 P, H;
      for (int i = 0; i < 3; ++i) P[i] = m * vc[i];
      P = define3(P, "p_" + b.name);
      const Vec3 Pw = times(Phi, L.w);
      H = define3(add(Pw, cross(c, P)), "h_" + b.name);
      momenta_.push_back({b.frame, P, H});
      Vec3 Pd, Hd;
      for (int i = 0; i < 3; ++i) {
        Pd[i] = g_.time_derivative(P[i]);
        Hd[i] = g_.time_derivative(H[i]);
      }
      const Vec3 Fin = add(Pd, cross(L.w, P)), Min = add(add(Hd, cross(L.w, H)), cross(L.v, P));
      const Vec3 gk = gravity_in(b.frame);
      Vec3 Fg;
      for (int i = 0; i < 3; ++i) Fg[i] = m * gk[i];
      const Vec3 Mg = cross(c, Fg);
      const Vec3 F = define3(sub(Fg, Fin), "F_" + b.name), Mm = define3(sub(Mg, Min), "T_" + b.name);
      for (int i = 0; i < 3; ++i) {
        L.f[i] += F[i];
        L.m[i] += Mm[i];
      }
      const Mat3 cx = skew(c), cxcx = mul(cx, cx);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          L.A[i][j] += g_.define(i == j ? m : ex(0), "IA_" + b.name);
          L.B[i][j] += g_.define(-m * cx[i][j], "IB_" + b.name);
          L.C[i][j] += g_.define(Phi[i][j] - m * cxcx[i][j], "IC_" + b.name);
        }
      kinetic_ += m * dot(vc, vc) / 2 + dot(L.w, Pw) / 2;
    }
  }
  static Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
  static Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

  void recursive_beams() {
    for (const auto& b : spec_.beams) {
      const std::string where = "beam '" + b.name + "'";
      const BeamTerms terms = beam_terms(b);
      const BeamSection<ex>& sec = terms.sec;
      auto times_mass = [&](const std::array<ex, 12>& x, const std::string& name) { return mass_times(terms, x, name); };
      std::string root = b.frame;
      for (int e = 0; e < b.elements; ++e) {
        const std::string node = e + 1 == b.elements ? b.end_frame : b.name + "_node" + std::to_string(e + 2);
        const std::string tag = b.name + (b.elements > 1 ? "_e" + std::to_string(e + 1) : "");
        frame(root, b.line, where);
        Link& L1 = links_.at(root);
        const Link& L2 = links_.at(node);
        const Vec3& r = L2.r;
        std::array<int, 6> idx;
        for (int i = 0; i < 6; ++i) idx[i] = coordinate_position(b.coordinates[6 * e + i]);
        // Nodal velocities in the co-rotational (root node) frame, linear in (v1, w1, element rates).
        std::array<ex, 12> w;
        const Vec3 w1r = cross(L1.w, r), rot = times(L2.R, L2.wl);
        for (int i = 0; i < 3; ++i) {
          w[i] = L1.v[i];
          w[3 + i] = L1.w[i];
          w[6 + i] = g_.define(L1.v[i] + w1r[i] + g_.time_derivative(r[i]), "wb_" + tag + "_" + std::to_string(6 + i));
          w[9 + i] = g_.define(L1.w[i] + rot[i], "wb_" + tag + "_" + std::to_string(9 + i));
        }
        // What a frame wrench is for a nodal-velocity covector y: (y0 + y6, y3 + y9 + r x y6).
        auto frame_wrench = [&](const std::array<ex, 12>& y, Vec3& f, Vec3& m) {
          const Vec3 y6 = {y[6], y[7], y[8]};
          const Vec3 ry = cross(r, y6);
          for (int i = 0; i < 3; ++i) {
            f[i] = y[i] + y[6 + i];
            m[i] = y[3 + i] + y[9 + i] + ry[i];
          }
        };
        const std::array<ex, 12> Mw = times_mass(w, "Mw_" + tag);
        ex T = 0;
        for (int k = 0; k < 12; ++k) T += w[k] * Mw[k];
        kinetic_ += T / 2;
        Vec3 P, H;
        frame_wrench(Mw, P, H);
        P = define3(P, "p_" + tag);
        H = define3(H, "h_" + tag);
        momenta_.push_back({root, P, H});
        Vec3 Pd, Hd;
        for (int i = 0; i < 3; ++i) {
          Pd[i] = g_.time_derivative(P[i]);
          Hd[i] = g_.time_derivative(H[i]);
        }
        const Vec3 Fin = define3(add(Pd, cross(L1.w, P)), "F_inertia_" + tag);
        const Vec3 Min = define3(add(add(Hd, cross(L1.w, H)), cross(L1.v, P)), "T_inertia_" + tag);
        for (int i = 0; i < 3; ++i) {
          L1.f[i] -= Fin[i];
          L1.m[i] -= Min[i];
        }
        // The element's own coordinates: Lagrange's equations with the root frame's twist held.
        std::array<std::array<ex, 12>, 6> Be;
        for (int i = 0; i < 6; ++i)
          for (int k = 0; k < 12; ++k)
            Be[i][k] = k < 6 ? ex(0) : g_.define(g_.derivative(w[k], eq_.qd[idx[i]]), "W_" + tag + "_" + std::to_string(k) + "_d" + spec_.coordinates[idx[i]].name);
        for (int i = 0; i < 6; ++i) {
          ex momentum = 0, dT = 0;
          for (int k = 6; k < 12; ++k) {
            momentum += Be[i][k] * Mw[k];
            dT += Mw[k] * g_.derivative(w[k], eq_.q[idx[i]]);
          }
          const ex pe = g_.define(momentum, "pe_" + tag + "_" + std::to_string(i));
          coordinate_momenta_.emplace_back(idx[i], pe);
          force_[idx[i]] -= g_.define(g_.time_derivative(pe) - dT, "inertia_" + tag + "_" + spec_.coordinates[idx[i]].name);
        }
        // Mass: the element's 12 x 12 block in (v1, w1, own rates) -- root composite, coupling
        // wrenches spread to the ancestors, own block.
        std::array<std::array<ex, 12>, 6> MBe;
        for (int i = 0; i < 6; ++i) MBe[i] = times_mass(Be[i], "MW_" + tag + "_d" + spec_.coordinates[idx[i]].name);
        for (int i = 0; i < 6; ++i)
          for (int m = i; m < 6; ++m) {
            ex s = 0;
            for (int k = 6; k < 12; ++k) s += Be[i][k] * MBe[m][k];
            add_mass(idx[i], idx[m], s);
          }
        for (int i = 0; i < 6; ++i) {
          Vec3 f, m;
          frame_wrench(MBe[i], f, m);
          // one statement each: the order of definition (so the generated text) must not be the
          // compiler's order of evaluating arguments
          const Vec3 md = define3(m, "MVe_" + tag + "_" + std::to_string(i) + "_m");
          const Vec3 fd = define3(f, "MVe_" + tag + "_" + std::to_string(i) + "_f");
          spread_mass(root, idx[i], fd, md, false, "MVe_" + tag + "_" + std::to_string(i));
        }
        for (int c = 0; c < 6; ++c) {
          std::array<ex, 12> col;
          for (auto& x : col) x = 0;
          if (c < 3) {
            col[c] = col[6 + c] = 1;
          } else {
            Vec3 unit = {0, 0, 0};
            unit[c - 3] = 1;
            const Vec3 ur = cross(unit, r);
            col[c] = col[9 + c - 3] = 1;
            for (int i = 0; i < 3; ++i) col[6 + i] = ur[i];
          }
          Vec3 f, m;
          frame_wrench(times_mass(col, "MV_" + tag + "_" + std::to_string(c)), f, m);
          for (int i = 0; i < 3; ++i) {
            if (c < 3) {
              L1.A[i][c] += f[i];
            } else {
              L1.B[i][c - 3] += f[i];
              L1.C[i][c - 3] += m[i];
            }
          }
        }
        // Elastic forces and Rayleigh damping on the end node's six deformations (node 1 is the frame).
        elastic_forces(terms, idx, tag);
        const Vec3 mean = mean_position(terms, idx);
        if (!weight_potential(terms, frames_.at(root), mean, tag).is_zero()) {
          const ex me = g_.define(sec.rho * sec.A * sec.L, "m_" + tag);
          const Vec3 g1 = gravity_in(root);
          Vec3 W;
          for (int i = 0; i < 3; ++i) W[i] = me * g1[i];
          W = define3(W, "weight_" + tag);
          add_force(root, mean, W);
          for (int i = 0; i < 6; ++i) force_[idx[i]] += g_.derivative(dot(W, mean), eq_.q[idx[i]]);
        }
        root = node;
      }
    }
  }

  void recursive_efforts() {
    int count = 0;
    for (const auto& e : spec_.efforts) {
      const std::string tag = "effort" + std::to_string(++count);
      switch (e.kind) {
        case EffortSpec::generalized_force: {
          const int j = coordinate_index(e.coordinate, e.line, "generalized_force");
          force_[j] += g_.define(parse(e.value, "generalized_force"), "Q_" + tag);
          break;
        }
        case EffortSpec::torque: {
          const BodySpec* on = body(e.body, e.line, "torque");
          const ex tau = g_.define(parse(e.value, "torque"), "torque_" + tag);
          const Vec3 axis = vec(e.axis, "torque axis");
          Vec3 T;
          for (int i = 0; i < 3; ++i) T[i] = tau * axis[i];
          add_moment(on->frame, T);
          if (e.reaction == "ground") break;
          const std::string ka = body(e.reaction, e.line, "torque")->frame;
          if (ka == "ground") break;
          // The axis in the reaction body's axes: up the relative rotations when it is an
          // ancestor, else through the ground rotations.
          Vec3 axis_a = axis;
          std::string k = on->frame;
          while (k != ka && k != "ground") {
            axis_a = define3(times(links_.at(k).R, axis_a), "axis_" + tag + "_in_" + links_.at(k).parent);
            k = links_.at(k).parent;
          }
          if (k != ka) {
            const FrameKinematics& kb = frames_.at(on->frame);
            const FrameKinematics& kk = frames_.at(ka);
            axis_a = define3(times_transposed(kk.R, times(kb.R, axis)), "axis_reaction_" + tag);
          }
          for (int i = 0; i < 3; ++i) T[i] = -tau * axis_a[i];
          add_moment(ka, T);
          break;
        }
        case EffortSpec::point_force: {
          frame(e.frame, e.line, "point_force");
          if (e.frame == "ground") break;
          add_force(e.frame, vec(e.point, "point_force point"), in_frame(e.frame, vec(e.force, "point_force force"), "F_" + tag));
          break;
        }
        case EffortSpec::spring_damper: {
          Vec3 delta;
          const Vec3 F = spring_damper_force(e, tag, delta);
          const Vec3 p1 = vec(e.point, "spring_damper point"), p2 = vec(e.other_point, "spring_damper other_point");
          if (e.frame != "ground") add_force(e.frame, p1, in_frame(e.frame, F, "F_" + tag));
          if (e.other != "ground") {
            const Vec3 Fo = in_frame(e.other, F, "F_" + tag);
            add_force(e.other, p2, {-Fo[0], -Fo[1], -Fo[2]});
          }
          break;
        }
      }
    }
  }
  void add_moment(const std::string& frame, const Vec3& T) {
    if (frame == "ground") return;
    Link& L = links_.at(frame);
    for (int i = 0; i < 3; ++i) L.m[i] += T[i];
  }

  // Leaves to root: wrenches projected on the partial twists (f), composite inertias carried to
  // the parents, and each coordinate's unit-acceleration wrench spread to its ancestors (M).
  void recursive_pass() {
    for (auto it = frame_order_.rbegin(); it != frame_order_.rend(); ++it) {
      const std::string& name = *it;
      Link& L = links_.at(name);
      L.f = define3(L.f, "wrench_" + name + "_f");
      L.m = define3(L.m, "wrench_" + name + "_m");
      L.A = define33(L.A, "Ic_" + name + "_A", true);
      L.B = define33(L.B, "Ic_" + name + "_B", false);
      L.C = define33(L.C, "Ic_" + name + "_C", true);
      for (const auto& [j, s] : L.S) force_[j] += dot6(s, L.f, L.m);
      for (const auto& [l, s] : L.S) {
        const Vec3 sv = {s[0], s[1], s[2]}, sw = {s[3], s[4], s[5]};
        const Vec3 f = define3(add(times(L.A, sv), times(L.B, sw)), "Is_" + name + "_d" + spec_.coordinates[l].name + "_f");
        const Vec3 m = define3(add(times_transposed(L.B, sv), times(L.C, sw)), "Is_" + name + "_d" + spec_.coordinates[l].name + "_m");
        spread_mass(name, l, f, m, true, "Is_" + name + "_d" + spec_.coordinates[l].name);
      }
      if (L.parent == "ground") continue;
      Link& P = links_.at(L.parent);
      Vec3 f = L.f, m = L.m;
      to_parent(L, f, m, "wrench_" + name + "_to_parent");
      for (int i = 0; i < 3; ++i) {
        P.f[i] += f[i];
        P.m[i] += m[i];
      }
      const Mat3 Rt = transposed(L.R);
      const Mat3 A1 = define33(mul(mul(L.R, L.A), Rt), "Ip_" + name + "_A", true);
      const Mat3 B1 = define33(mul(mul(L.R, L.B), Rt), "Ip_" + name + "_B", false);
      const Mat3 C1 = define33(mul(mul(L.R, L.C), Rt), "Ip_" + name + "_C", true);
      const Mat3 rx = skew(L.r);
      const Mat3 Arx = mul(A1, rx), rxB = mul(rx, B1), rxArx = mul(rx, Arx);
      // C gets C' + [r]x B' - B'' [r]x - [r]x A' [r]x, and B'' [r]x = -([r]x B')'.
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          P.A[i][j] += A1[i][j];
          P.B[i][j] += B1[i][j] - Arx[i][j];
          P.C[i][j] += C1[i][j] + rxB[i][j] + rxB[j][i] - rxArx[i][j];
        }
    }
  }

  void recursive() {
    mass_.assign(eq_.n * eq_.n, ex(0));
    force_.assign(eq_.n, ex(0));
    kinetic_ = 0;
    potential_ = 0;
    gravity_ = vec(spec_.gravity, "gravity");
    build_links();
    recursive_bodies();
    recursive_beams();
    recursive_efforts();
    recursive_pass();
  }

  // M qdd without M (for the Newton residual M qdd - f): what the accelerations add to the rate of
  // change of every momentum of the recursive pass, carried leaves to root as wrenches and
  // projected on the partial twists, as f is (Newton-Euler with the accelerations alone: linear in
  // the frames, where M is coordinates x depth). The body-by-body formulation has no such pass:
  // left empty there, and the runtime multiplies M by qdd.
  void mass_times_acceleration() {
    const int n = eq_.n;
    std::vector<ex> mqdd(size_t(n), ex(0));
    if (momenta_.empty() && coordinate_momenta_.empty()) return;
    const std::vector<ex> armature = armatures();
    for (int j = 0; j < n; ++j) mqdd[size_t(j)] += armature[size_t(j)] * eq_.qdd[size_t(j)];
    std::map<std::string, std::pair<Vec3, Vec3>> wrench;  // per frame, in its axes, about its origin
    for (const auto& m : momenta_) {
      auto& w = wrench.try_emplace(m.frame, Vec3{0, 0, 0}, Vec3{0, 0, 0}).first->second;
      for (int i = 0; i < 3; ++i) {
        w.first[i] += g_.acceleration_part(m.linear[i]);
        w.second[i] += g_.acceleration_part(m.angular[i]);
      }
    }
    for (const auto& [j, pe] : coordinate_momenta_) mqdd[size_t(j)] += g_.acceleration_part(pe);
    for (auto it = frame_order_.rbegin(); it != frame_order_.rend(); ++it) {
      const std::string& name = *it;
      const Link& L = links_.at(name);
      auto found = wrench.find(name);
      if (found == wrench.end()) continue;  // no momentum at or below this frame
      Vec3 f = define3(found->second.first, "Mqdd_wrench_" + name + "_f");
      Vec3 m = define3(found->second.second, "Mqdd_wrench_" + name + "_m");
      for (const auto& [j, s] : L.S) mqdd[size_t(j)] += dot6(s, f, m);
      if (L.parent == "ground") continue;
      to_parent(L, f, m, "Mqdd_wrench_" + name + "_to_parent");
      auto& p = wrench.try_emplace(L.parent, Vec3{0, 0, 0}, Vec3{0, 0, 0}).first->second;
      for (int i = 0; i < 3; ++i) {
        p.first[i] += f[i];
        p.second[i] += m[i];
      }
    }
    eq_.mass_times_acceleration.resize(size_t(n));
    for (int j = 0; j < n; ++j) eq_.mass_times_acceleration[size_t(j)] = g_.define(mqdd[size_t(j)], "Mqdd_" + std::to_string(j));
  }
  struct Momentum {
    std::string frame;  // whose axes, about whose origin
    Vec3 linear, angular;
  };
  std::vector<Momentum> momenta_;                      // the recursive pass's bodies and beam elements
  std::vector<std::pair<int, ex>> coordinate_momenta_;  // a beam element's own coordinates

  std::map<std::string, Link> links_;
  std::map<std::string, std::string> parent_;

  int coordinate_index(const std::string& name, int line, const std::string& who) const {
    const int i = coordinate_position(name);
    if (i < 0) fail(line, who + " names coordinate '" + name + "', which is not defined");
    return i;
  }
  const BodySpec* body(const std::string& name, int line, const std::string& who) const {
    for (const auto& b : spec_.bodies)
      if (b.name == name) return &b;
    fail(line, who + " names body '" + name + "', which is not defined");
  }

  void efforts() {
    int count = 0;
    for (const auto& e : spec_.efforts) {
      const std::string tag = "effort" + std::to_string(++count);
      switch (e.kind) {
        case EffortSpec::generalized_force: {
          const int j = coordinate_index(e.coordinate, e.line, "generalized_force");
          force_[j] += g_.define(parse(e.value, "generalized_force"), "Q_" + tag);
          break;
        }
        case EffortSpec::torque: {
          const BodySpec* on = body(e.body, e.line, "torque");
          const FrameKinematics& kb = frames_.at(on->frame);
          const FrameKinematics* ka = nullptr;
          if (e.reaction != "ground") ka = &frames_.at(body(e.reaction, e.line, "torque")->frame);
          const ex tau = g_.define(parse(e.value, "torque"), "torque_" + tag);
          const Vec3 axis = vec(e.axis, "torque axis");
          const std::vector<Vec3> thb = angular_partials(kb.w, "w_" + on->frame);
          // The axis in the reaction body's axes: R_a^T R_b axis.
          Vec3 axis_a;
          std::vector<Vec3> tha;
          if (ka) {
            tha = angular_partials(ka->w, "w_" + body(e.reaction, e.line, "torque")->frame);
            Vec3 axis_ground;
            for (int i = 0; i < 3; ++i)
              axis_ground[i] = g_.define(kb.R[i][0] * axis[0] + kb.R[i][1] * axis[1] + kb.R[i][2] * axis[2],
                                         "axis_" + tag + "_" + axis_name[i]);
            for (int i = 0; i < 3; ++i)
              axis_a[i] = g_.define(ka->R[0][i] * axis_ground[0] + ka->R[1][i] * axis_ground[1] +
                                        ka->R[2][i] * axis_ground[2],
                                    "axis_reaction_" + tag + "_" + axis_name[i]);
          }
          for (int j = 0; j < eq_.n; ++j) {
            ex arm = dot(axis, thb[j]);
            if (ka) arm -= dot(axis_a, tha[j]);
            force_[j] += tau * arm;
          }
          break;
        }
        case EffortSpec::point_force: {
          const FrameKinematics& k = frame(e.frame, e.line, "point_force");
          const Vec3 x = point_in_ground(k, vec(e.point, "point_force point"), "x_" + tag);
          const std::vector<Vec3> d = partials(x, "x_" + tag);
          const Vec3 F = vec(e.force, "point_force force");
          for (int j = 0; j < eq_.n; ++j) force_[j] += dot(d[j], F);
          break;
        }
        case EffortSpec::spring_damper: {
          Vec3 delta;
          const Vec3 F = spring_damper_force(e, tag, delta);
          const std::vector<Vec3> d = partials(delta, "delta_" + tag);
          for (int j = 0; j < eq_.n; ++j) force_[j] += dot(d[j], F);
          break;
        }
      }
    }
  }

  // Each coordinate's armature (rotor inertia reflected to it): on M's diagonal and in the kinetic
  // energy; zero (the default) adds nothing to the generated code.
  std::vector<ex> armatures() {
    std::vector<ex> a;
    for (const auto& c : spec_.coordinates) a.push_back(parse(c.armature, "coordinate '" + c.name + "' armature"));
    return a;
  }

  void finish() {
    const int n = eq_.n;
    const std::vector<ex> armature = armatures();
    for (int j = 0; j < n; ++j)
      if (!armature[size_t(j)].is_zero()) {
        mass_[size_t(j + n * j)] += armature[size_t(j)];
        kinetic_ += armature[size_t(j)] * eq_.qd[size_t(j)] * eq_.qd[size_t(j)] / 2;
      }
    eq_.mass_matrix.assign(n * n, ex(0));
    eq_.forces.assign(n, ex(0));
    for (int j = 0; j < n; ++j) {
      for (int l = j; l < n; ++l) {
        ex mjl = g_.define(mass_[j + n * l], "M_" + std::to_string(j) + "_" + std::to_string(l));
        eq_.mass_matrix[j + n * l] = mjl;
        eq_.mass_matrix[l + n * j] = mjl;
      }
      eq_.forces[j] = g_.define(force_[j], "f_" + std::to_string(j));
    }
    eq_.kinetic_energy = g_.define(kinetic_, "kinetic_energy");
    eq_.potential_energy = g_.define(potential_, "potential_energy");

    const int nu = static_cast<int>(eq_.u.size());
    eq_.dforces_dq.assign(n * n, ex(0));
    eq_.dforces_dqd.assign(n * n, ex(0));
    eq_.dMqdd_dq.assign(n * n, ex(0));
    eq_.dforces_du.assign(n * nu, ex(0));
    for (int j = 0; j < n; ++j) {
      ex mqdd = 0;
      for (int l = 0; l < n && !eq_.difference_jacobians; ++l) mqdd += eq_.mass_matrix[j + n * l] * eq_.qdd[l];
      if (eq_.tangent_jacobians) {
        eq_.tangent_forces.push_back(g_.define(g_.directional_derivative(eq_.forces[j]), "tan_f_" + std::to_string(j)));
        eq_.tangent_Mqdd.push_back(g_.define(g_.directional_derivative(mqdd), "tan_Mqdd_" + std::to_string(j)));
      }
      for (int k = 0; k < n && !eq_.tangent_jacobians && !eq_.difference_jacobians; ++k) {
        const std::string dj = std::to_string(j) + "_d" + spec_.coordinates[k].name;
        eq_.dforces_dq[j + n * k] = g_.define(g_.derivative(eq_.forces[j], eq_.q[k]), "df_" + dj);
        eq_.dforces_dqd[j + n * k] = g_.define(g_.derivative(eq_.forces[j], eq_.qd[k]), "df_" + dj + "_dot");
        eq_.dMqdd_dq[j + n * k] = g_.define(g_.derivative(mqdd, eq_.q[k]), "dMqdd_" + dj);
      }
      for (int m = 0; m < nu; ++m)
        eq_.dforces_du[j + n * m] =
            g_.define(g_.derivative(eq_.forces[j], eq_.u[m]), "df_" + std::to_string(j) + "_d" + spec_.inputs[m].text);
    }

    for (const auto& o : spec_.outputs) {
      const FrameKinematics& k = frame(o.text, o.line, "output");
      OutputFrame out;
      out.name = o.text;
      for (int i = 0; i < 3; ++i) {
        out.position[i] = k.p[i];
        for (int j = 0; j < 3; ++j) out.rotation[i + 3 * j] = k.R[i][j];
      }
      out.velocity = time_derivative(k.p, "v_" + o.text);
      for (int i = 0; i < 3; ++i)
        out.angular_velocity[i] =
            g_.define(k.R[i][0] * k.w[0] + k.R[i][1] * k.w[1] + k.R[i][2] * k.w[2], "omega_" + o.text + "_" + axis_name[i]);
      const std::vector<Vec3> d = partials(k.p, "p_" + o.text);
      const std::vector<Vec3> th = angular_partials(k.w, "w_" + o.text);
      out.jacobian.assign(6 * n, ex(0));
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < 3; ++i) {
          out.jacobian[i + 6 * j] = d[j][i];
          out.jacobian[3 + i + 6 * j] = g_.define(k.R[i][0] * th[j][0] + k.R[i][1] * th[j][1] + k.R[i][2] * th[j][2],
                                                  "J_" + o.text + "_w" + axis_name[i] + "_d" + spec_.coordinates[j].name);
        }
      eq_.outputs.push_back(out);
    }
    std::map<std::string, int> index;
    for (const auto& name : frame_order_) {
      const FrameKinematics& k = frames_.at(name);
      FramePose f;
      f.name = name;
      const std::string& parent = parent_.at(name);
      f.parent = parent == "ground" ? -1 : index.at(parent);
      for (int i = 0; i < 3; ++i) {
        f.position[i] = k.p[i];
        for (int j = 0; j < 3; ++j) f.rotation[i + 3 * j] = k.R[i][j];
      }
      if (auto it = beam_rest_length_.find(name); it != beam_rest_length_.end()) f.rest_length = it->second;
      index[name] = static_cast<int>(eq_.frames.size());
      eq_.frames.push_back(f);
    }
  }

  const ModelSpec& spec_;
  Equations& eq_;
  Graph& g_;
  Formulation formulation_;
  JacobianMethod jacobians_;
  GiNaC::symtab table_;
  std::map<GiNaC::ex, double, GiNaC::ex_is_less> numeric_;
  std::map<std::string, int> declared_;
  std::map<std::string, FrameKinematics> frames_;
  std::map<std::string, std::vector<Elementary>> chains_, beam_chains_;
  std::vector<FrameSpec> beam_frames_;
  std::vector<std::string> frame_order_;
  std::map<std::string, ex> beam_rest_length_;  // beam node frame -> element length
  std::vector<ex> mass_, force_;
  ex kinetic_, potential_;
  Vec3 gravity_;
};

}  // namespace

void build_equations(const ModelSpec& spec, Equations& eq, Formulation formulation, JacobianMethod jacobians) {
  eq.spec = spec;
  Builder(eq.spec, eq, formulation, jacobians).run();
}

}  // namespace robomill::gen
