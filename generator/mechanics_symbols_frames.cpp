// Builder, symbols and frames: the model's names declared as graph variables (coordinates, rates,
// inputs, parameters, t), its expressions parsed against them, and each frame's transform chain
// (rotx/roty/rotz/disp, a beam element's end node from its first, seed Eq. 6) made into the
// frame's rotation, origin and angular velocity, parents before children.
#include "mechanics_builder.hpp"

#include <algorithm>
#include <cctype>
#include <functional>

namespace robomill::gen::detail {

void Builder::declare(const std::string& name, int line, const std::string& what) {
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

void Builder::declare_symbols() {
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

ex Builder::parse(const Text& text, const std::string& what) {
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
bool Builder::evaluate(const ex& e, double& value, int line) const {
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

std::vector<std::string> Builder::split_top(const std::string& s, char sep) {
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

std::string Builder::trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t\n\r"), b = s.find_last_not_of(" \t\n\r");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

std::vector<Builder::Elementary> Builder::parse_chain(const FrameSpec& f) {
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

void Builder::resolve_frames() {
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

int Builder::coordinate_position(const std::string& name) const {
  for (int i = 0; i < eq_.n; ++i)
    if (spec_.coordinates[i].name == name) return i;
  return -1;
}

// The rotation matrix of an elementary rotation (rotx/roty/rotz) and its angle, as graph nodes.
Mat3 Builder::elementary_rotation(const Elementary& e, const std::string& tag, ex& angle) {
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

FrameKinematics Builder::build_frame(const std::string& name, FrameKinematics k,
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

const FrameKinematics& Builder::frame(const std::string& name, int line, const std::string& who) {
  auto it = frames_.find(name);
  if (it == frames_.end()) fail(line, who + " names frame '" + name + "', which is not defined");
  return it->second;
}

}  // namespace robomill::gen::detail
