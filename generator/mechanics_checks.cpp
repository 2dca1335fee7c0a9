// Builder, checks: what the model's structure asks of its parameters (masses, inertias, beam
// sections, parameter-only denominators, effort coefficients), checked at the defaults and carried
// into the generated code for the values of a run; every coordinate used; M positive definite.
#include "mechanics_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "core/parameter_checks.hpp"

namespace robomill::gen::detail {

void Builder::check_bodies() {
  std::set<std::string> names;
  for (const auto& b : spec_.bodies) {
    const std::string who = "body '" + b.name + "'";
    if (!names.insert(b.name).second) fail(b.line, who + " is defined twice");
    frame(b.frame, b.line, who);
  }
}

// Quantities of the parameters alone that the structure constrains, checked here at the
// defaults and carried into the generated code for the values of a run.
bool Builder::parameter_only(const ex& e) const {
  for (const auto& s : {&eq_.q, &eq_.qd, &eq_.u})
    for (const auto& x : *s)
      if (e.has(x)) return false;
  return !e.has(eq_.t);
}

void Builder::add_check(ParameterCheck::Kind kind, const std::string& what, int line, const std::vector<ex>& values) {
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
std::string Builder::canonical_text(const ex& e) {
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
std::string Builder::readable_text(const ex& e) {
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
void Builder::find_denominators(const ex& e, std::map<std::string, ex>& found) const {
  if (GiNaC::is_a<GiNaC::power>(e) && GiNaC::is_a<GiNaC::numeric>(e.op(1)) &&
      GiNaC::ex_to<GiNaC::numeric>(e.op(1)).is_negative() && parameter_only(e.op(0)) &&
      !GiNaC::is_a<GiNaC::numeric>(e.op(0))) {
    found.emplace(canonical_text(e.op(0)), e.op(0));
  }
  for (size_t i = 0; i < e.nops(); ++i) find_denominators(e.op(i), found);
}

void Builder::add_denominator_checks(const ex& e, const std::string& what, int line, std::set<std::string>& seen) {
  std::map<std::string, ex> found;
  find_denominators(e, found);
  for (const auto& [text, d] : found)
    if (seen.insert(text).second) add_check(ParameterCheck::nonzero, "the denominator " + text + " of " + what, line, {d});
}

void Builder::collect_parameter_checks() {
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
void Builder::effort_coefficient_checks() {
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
void Builder::check_mass_matrix() {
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

void Builder::check_coordinate_use() {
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

}  // namespace robomill::gen::detail
