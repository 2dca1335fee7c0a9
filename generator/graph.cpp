#include "graph.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

namespace robomill::gen {
using GiNaC::ex;
using GiNaC::ex_to;
using GiNaC::is_a;

std::string sanitize(const std::string& text) {
  std::string out;
  for (char c : text) out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  if (out.empty() || std::isdigit(static_cast<unsigned char>(out[0]))) out = "v" + out;
  return out;
}

namespace {
bool has_bit(const std::vector<uint64_t>& bits, int i) { return (bits[i / 64] >> (i % 64)) & 1u; }

bool is_trivial(const ex& e) {
  if (is_a<GiNaC::numeric>(e) || is_a<GiNaC::symbol>(e)) return true;
  if (is_a<GiNaC::mul>(e) && e.nops() == 2)
    return (is_a<GiNaC::numeric>(e.op(0)) && is_a<GiNaC::symbol>(e.op(1))) ||
           (is_a<GiNaC::numeric>(e.op(1)) && is_a<GiNaC::symbol>(e.op(0)));
  return false;
}

struct Hoister : GiNaC::map_function {
  std::function<ex(const ex&)> f;
  ex operator()(const ex& e) override { return f(e); }
};
}  // namespace

GiNaC::symbol Graph::add_variable(const std::string& name, VariableKind kind, int index) {
  GiNaC::symbol s(name);
  variable_index_[s] = static_cast<int>(variables_.size());
  variables_.push_back({s, name, kind, index});
  name_use_[sanitize(name)] = 1;
  parameter_mask_.assign((variables_.size() + 63) / 64, 0);
  rate_mask_.assign((variables_.size() + 63) / 64, 0);
  for (size_t i = 0; i < variables_.size(); ++i) {
    if (variables_[i].kind == VariableKind::parameter) parameter_mask_[i / 64] |= uint64_t(1) << (i % 64);
    if (variables_[i].kind == VariableKind::rate) rate_mask_[i / 64] |= uint64_t(1) << (i % 64);
  }
  return s;
}

int Graph::node_of(const ex& s) const {
  auto it = node_index_.find(s);
  return it == node_index_.end() ? -1 : it->second;
}
int Graph::variable_of(const ex& s) const {
  auto it = variable_index_.find(s);
  return it == variable_index_.end() ? -1 : it->second;
}
std::string Graph::name_of(const ex& s) const {
  int n = node_of(s);
  if (n >= 0) return nodes_[n].name;
  int v = variable_of(s);
  if (v >= 0) return variables_[v].name;
  return "?";
}

namespace {
void collect_symbols(const ex& e, std::vector<ex>& out) {
  if (is_a<GiNaC::symbol>(e)) {
    for (const auto& s : out)
      if (s.is_equal(e)) return;
    out.push_back(e);
    return;
  }
  for (size_t i = 0; i < e.nops(); ++i) collect_symbols(e.op(i), out);
}
}  // namespace

// In creation order (variables, then intermediates), so that what is built from them is built in
// the same order on every run.
void Graph::symbols_in(const ex& e, std::vector<ex>& out) const {
  const size_t first = out.size();
  collect_symbols(e, out);
  auto rank = [this](const ex& s) {
    const int v = variable_of(s);
    return v >= 0 ? v : static_cast<int>(variables_.size()) + node_of(s);
  };
  std::sort(out.begin() + first, out.end(), [&](const ex& a, const ex& b) { return rank(a) < rank(b); });
}

// GiNaC stores a sum inside a product with a sign it picks by hash order: (a - b) k or -(b - a) k.
// These helpers choose the sign from a run-independent key instead.
std::string Graph::term_key(const ex& t) const {
  std::string key = canonical(t);  // the sign is not part of a term's place
  return (!key.empty() && key[0] == '-') ? key.substr(1) : key;
}

bool Graph::is_negative_term(const ex& t) const {
  const std::string key = canonical(t);
  return !key.empty() && key[0] == '-';
}

bool Graph::leads_negative(const ex& sum) const {
  if (!is_a<GiNaC::add>(sum)) return false;
  std::string best;
  bool negative = false;
  for (size_t i = 0; i < sum.nops(); ++i) {
    const std::string k = term_key(sum.op(i));
    if (i == 0 || k < best) {
      best = k;
      negative = is_negative_term(sum.op(i));
    } else if (k == best) {
      negative = negative && is_negative_term(sum.op(i));  // order-free rule for ties
    }
  }
  return negative;
}

std::string Graph::canonical(const ex& e) const {
  if (is_a<GiNaC::symbol>(e)) return name_of(e);
  if (e.nops() == 0) return canonical_uncached(e);
  if (auto it = canonical_cache_.find(e); it != canonical_cache_.end()) return it->second;
  std::string c = canonical_uncached(e);
  canonical_cache_.emplace(e, c);
  return c;
}

std::string Graph::canonical_uncached(const ex& e) const {
  if (is_a<GiNaC::symbol>(e)) return name_of(e);
  if (is_a<GiNaC::numeric>(e)) {
    std::ostringstream s;
    s << e;
    return s.str();
  }
  std::string head;
  std::vector<std::string> parts;
  if (is_a<GiNaC::add>(e)) {
    if (leads_negative(e)) return "-" + canonical(-e);
    head = "+";
    for (size_t i = 0; i < e.nops(); ++i) parts.push_back(canonical(e.op(i)));
  } else if (is_a<GiNaC::mul>(e)) {
    head = "*";
    bool negative = false;
    for (size_t i = 0; i < e.nops(); ++i) {
      ex f = e.op(i);
      if (is_a<GiNaC::numeric>(f)) {
        GiNaC::numeric c = ex_to<GiNaC::numeric>(f);
        if (c.is_negative()) negative = !negative;
        if (GiNaC::abs(c).is_equal(1)) continue;  // -x and x differ by the sign alone
        std::ostringstream s;
        s << GiNaC::abs(c);
        parts.push_back(s.str());
        continue;
      }
      if (is_a<GiNaC::power>(f) && leads_negative(f.op(0)) && is_a<GiNaC::numeric>(f.op(1)) &&
          ex_to<GiNaC::numeric>(f.op(1)).is_integer()) {
        if (ex_to<GiNaC::numeric>(f.op(1)).is_odd()) negative = !negative;
        parts.push_back("^(" + canonical(-f.op(0)) + "," + canonical(f.op(1)) + ")");
        continue;
      }
      std::string c = canonical(f);
      if (c[0] == '-') {
        negative = !negative;
        c = c.substr(1);
      }
      parts.push_back(c);
    }
    if (parts.size() == 1) return (negative ? "-" : "") + parts[0];  // -x is x with a sign
    if (negative) head = "-*";
  } else if (is_a<GiNaC::power>(e)) {
    head = "^";
    for (size_t i = 0; i < e.nops(); ++i) parts.push_back(canonical(e.op(i)));
  } else if (is_a<GiNaC::function>(e)) {
    head = ex_to<GiNaC::function>(e).get_name();
    for (size_t i = 0; i < e.nops(); ++i) parts.push_back(canonical(e.op(i)));
  } else {
    std::ostringstream s;
    s << e;
    return s.str();
  }
  if (head == "+" || head == "*" || head == "-*") std::sort(parts.begin(), parts.end());
  std::string out = head + "(";
  for (size_t i = 0; i < parts.size(); ++i) out += (i ? "," : "") + parts[i];
  return out + ")";
}

std::vector<ex> Graph::sorted_operands(const ex& e) const {
  std::vector<std::pair<std::string, ex>> keyed;
  const bool sum = is_a<GiNaC::add>(e);
  for (size_t i = 0; i < e.nops(); ++i)
    if (sum) {
      keyed.emplace_back(term_key(e.op(i)) + (is_negative_term(e.op(i)) ? "|-" : "|+"), e.op(i));
    } else {
      std::string key = canonical(e.op(i));  // a factor's sign is not part of its place
      if (!key.empty() && key[0] == '-') key = key.substr(1);
      keyed.emplace_back(key, e.op(i));
    }
  if (is_a<GiNaC::add>(e) || is_a<GiNaC::mul>(e))
    std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<ex> out;
  for (auto& k : keyed) out.push_back(k.second);
  return out;
}

std::vector<uint64_t> Graph::dependencies(const ex& e) const {
  std::vector<uint64_t> bits((variables_.size() + 63) / 64, 0);
  std::vector<ex> syms;
  symbols_in(e, syms);
  for (const auto& s : syms) {
    if (int v = variable_of(s); v >= 0) {
      bits[v / 64] |= uint64_t(1) << (v % 64);
    } else if (int n = node_of(s); n >= 0) {
      for (size_t w = 0; w < bits.size(); ++w) bits[w] |= nodes_[n].depends[w];
    }
  }
  return bits;
}

bool Graph::depends_on(const ex& e, const GiNaC::symbol& x) const {
  int v = variable_of(x);
  if (v < 0) return false;
  if (is_a<GiNaC::numeric>(e)) return false;
  return has_bit(dependencies(e), v);
}

std::string Graph::unique_name(const std::string& hint) {
  std::string base = sanitize(hint);
  int& uses = name_use_[base];
  ++uses;
  return uses == 1 ? base : base + "_" + std::to_string(uses);
}

// Replaces each function call inside e by its intermediate, visiting operands in canonical order
// so that the intermediates are created in the same order on every run.
ex Graph::map_operands(const ex& e, const std::string& hint) {
  std::vector<std::pair<ex, ex>> done;
  for (const ex& op : sorted_operands(e)) done.emplace_back(op, hoist_functions(op, hint));
  Hoister h;
  h.f = [&](const ex& x) {
    for (const auto& [from, to] : done)
      if (from.is_equal(x)) return to;
    return hoist_functions(x, hint);
  };
  return e.map(h);
}

ex Graph::hoist_functions(const ex& e, const std::string& hint) {
  if (e.nops() == 0) return e;
  ex mapped = map_operands(e, hint);
  if (!is_a<GiNaC::function>(mapped)) return mapped;
  const std::string fname = ex_to<GiNaC::function>(mapped).get_name();
  std::string name = fname + "_";
  if (mapped.nops() == 1 && is_a<GiNaC::symbol>(mapped.op(0)))
    name += name_of(mapped.op(0));
  else
    name += hint;
  return define(mapped, name);
}

// Every sum inside a product (or an integer power) gets the sign of its run-independent leading
// term, so that GiNaC collects (a - b) x and -(b - a) x into one term and prints the same way on
// every run.
ex Graph::sign_normal(const ex& e) const {
  if (e.nops() == 0 || is_a<GiNaC::function>(e)) return e;
  if (is_a<GiNaC::add>(e)) {
    ex sum = 0;
    for (size_t i = 0; i < e.nops(); ++i) sum += sign_normal(e.op(i));
    return sum;
  }
  if (is_a<GiNaC::mul>(e)) {
    ex product = 1;
    for (size_t i = 0; i < e.nops(); ++i) {
      ex f = sign_normal(e.op(i));
      if (leads_negative(f)) {
        product = product * (-1) * (-f);
      } else if (is_a<GiNaC::power>(f) && leads_negative(f.op(0)) && is_a<GiNaC::numeric>(f.op(1)) &&
                 ex_to<GiNaC::numeric>(f.op(1)).is_integer()) {
        const bool odd = ex_to<GiNaC::numeric>(f.op(1)).is_odd();
        product = product * (odd ? -1 : 1) * GiNaC::pow(-f.op(0), f.op(1));
      } else {
        product = product * f;
      }
    }
    return product;
  }
  if (is_a<GiNaC::power>(e)) return GiNaC::pow(sign_normal(e.op(0)), e.op(1));
  return e;
}

ex Graph::define(const ex& e_in, const std::string& hint) {
  ex e;
  if (is_a<GiNaC::function>(e_in)) {
    e = map_operands(e_in, hint);
  } else {
    e = hoist_functions(e_in, hint);
  }
  e = sign_normal(e);
  if (is_trivial(e)) return e;
  if (auto it = by_definition_.find(e); it != by_definition_.end()) return nodes_[it->second].symbol;
  Node n;
  n.name = unique_name(hint);
  n.symbol = GiNaC::symbol(n.name);
  n.definition = e;
  n.depends = dependencies(e);
  n.constant = true;
  for (size_t w = 0; w < n.depends.size(); ++w)
    if (n.depends[w] & ~parameter_mask_[w]) n.constant = false;
  const int index = static_cast<int>(nodes_.size());
  node_index_[n.symbol] = index;
  by_definition_[e] = index;
  GiNaC::symbol s = n.symbol;
  nodes_.push_back(std::move(n));
  return s;
}

ex Graph::derivative(const ex& e, const GiNaC::symbol& x) {
  const int v = variable_of(x);
  if (v < 0 || is_a<GiNaC::numeric>(e)) return 0;
  std::vector<ex> syms;
  symbols_in(e, syms);
  ex result = 0;
  for (const auto& s : syms) {
    if (s.is_equal(x)) {
      result += e.diff(x);
    } else if (int n = node_of(s); n >= 0 && has_bit(nodes_[n].depends, v)) {
      ex dn = node_derivative(n, v);
      if (!dn.is_zero()) result += e.diff(ex_to<GiNaC::symbol>(s)) * dn;
    }
  }
  return result;
}

ex Graph::node_derivative(int n, int v) {
  const auto key = std::make_pair(n, v);
  if (auto it = derivative_memo_.find(key); it != derivative_memo_.end()) return it->second;
  const ex definition = nodes_[n].definition;
  const std::string name = "d" + nodes_[n].name + "_d" + variables_[v].name;
  ex d = define(derivative(definition, variables_[v].symbol), name);
  derivative_memo_[key] = d;
  return d;
}

// What each variable changes by along a field: the motion (dq/dt = qd, dt/dt = 1, dqd/dt left
// out: the accelerations are the unknowns), the accelerations alone (dqd/dt = qdd) or a tangent
// direction (dq, dqd).
const std::vector<ex>& Graph::seeds(Field field) {
  std::vector<ex>& seed = seeds_[static_cast<int>(field)];
  if (seed.size() == variables_.size()) return seed;
  seed.assign(variables_.size(), ex(0));
  auto partner = [&](VariableKind kind, int index) -> ex {
    for (const auto& r : variables_)
      if (r.kind == kind && r.index == index) return r.symbol;
    return 0;
  };
  for (size_t v = 0; v < variables_.size(); ++v) {
    const Variable& var = variables_[v];
    if (field == Field::motion) {
      if (var.kind == VariableKind::time) seed[v] = 1;
      if (var.kind == VariableKind::coordinate) seed[v] = partner(VariableKind::rate, var.index);
    } else if (field == Field::acceleration) {
      if (var.kind == VariableKind::rate) seed[v] = partner(VariableKind::acceleration, var.index);
    } else {
      if (var.kind == VariableKind::coordinate) seed[v] = partner(VariableKind::direction, var.index);
      if (var.kind == VariableKind::rate) seed[v] = partner(VariableKind::direction_rate, var.index);
    }
  }
  return seed;
}

ex Graph::along(const ex& e, Field field) {
  if (is_a<GiNaC::numeric>(e)) return 0;
  std::vector<ex> syms;
  symbols_in(e, syms);
  ex result = 0;
  for (const auto& s : syms) {
    if (int v = variable_of(s); v >= 0) {
      const ex seed = seeds(field)[v];
      if (!seed.is_zero()) result += e.diff(variables_[v].symbol) * seed;
    } else if (int n = node_of(s); n >= 0 && !nodes_[n].constant) {
      if (field == Field::acceleration && !depends_on_rates(n)) continue;  // positions: no part
      ex dn = node_along(n, field);
      if (!dn.is_zero()) result += e.diff(ex_to<GiNaC::symbol>(s)) * dn;
    }
  }
  return result;
}

ex Graph::node_along(int n, Field field) {
  auto& memo = along_memo_[static_cast<int>(field)];
  if (auto it = memo.find(n); it != memo.end()) return it->second;
  const ex definition = nodes_[n].definition;
  const std::string name = field == Field::motion         ? nodes_[n].name + "_dot"
                           : field == Field::acceleration ? nodes_[n].name + "_acc"
                                                          : "tan_" + nodes_[n].name;
  auto rule = field == Field::motion ? motion_rules_.find(n) : motion_rules_.end();
  ex d = define(rule != motion_rules_.end() ? rule->second() : along(definition, field), name);
  memo[n] = d;
  return d;
}

void Graph::set_time_derivative_rule(const ex& node, std::function<ex()> rule) {
  const int n = node_of(node);
  if (n < 0 || along_memo_[static_cast<int>(Field::motion)].count(n)) return;
  motion_rules_.emplace(n, std::move(rule));
}

ex Graph::time_derivative(const ex& e) { return along(e, Field::motion); }
ex Graph::directional_derivative(const ex& e) { return along(e, Field::direction); }
ex Graph::acceleration_part(const ex& e) { return along(e, Field::acceleration); }
bool Graph::depends_on_rates(int n) const {
  for (size_t w = 0; w < rate_mask_.size(); ++w)
    if (nodes_[n].depends[w] & rate_mask_[w]) return true;
  return false;
}

NumericEvaluator::NumericEvaluator(const Graph& graph, const std::vector<ex>& targets)
    : graph_(graph), targets_(targets), node_values_(graph.nodes().size(), 0.0) {
  const auto& nodes = graph.nodes();
  std::vector<char> needed(nodes.size(), 0);
  std::vector<ex> pending(targets.begin(), targets.end());
  while (!pending.empty()) {
    const ex e = pending.back();
    pending.pop_back();
    if (is_a<GiNaC::symbol>(e)) {
      const int k = graph.node_of(e);
      if (k >= 0 && !needed[size_t(k)]) {
        needed[size_t(k)] = 1;
        pending.push_back(nodes[size_t(k)].definition);
      }
      continue;
    }
    for (size_t i = 0; i < e.nops(); ++i) pending.push_back(e.op(i));
  }
  for (size_t k = 0; k < nodes.size(); ++k)
    if (needed[k]) needed_.push_back(int(k));
}

bool NumericEvaluator::evaluate(const std::vector<double>& variable_values, std::vector<double>& target_values) {
  for (int k : needed_)
    if (!value(graph_.nodes()[size_t(k)].definition, variable_values, node_values_[size_t(k)])) return false;
  target_values.resize(targets_.size());
  for (size_t i = 0; i < targets_.size(); ++i)
    if (!value(targets_[i], variable_values, target_values[i])) return false;
  return true;
}

bool NumericEvaluator::value(const ex& e, const std::vector<double>& variable_values, double& out) const {
  if (is_a<GiNaC::numeric>(e)) {
    const GiNaC::numeric& x = ex_to<GiNaC::numeric>(e);
    if (!x.is_real()) return false;
    out = x.to_double();
    return true;
  }
  if (is_a<GiNaC::symbol>(e)) {
    if (const int v = graph_.variable_of(e); v >= 0) {
      out = variable_values[size_t(v)];
      return true;
    }
    if (const int k = graph_.node_of(e); k >= 0) {
      out = node_values_[size_t(k)];
      return true;
    }
    return false;
  }
  if (is_a<GiNaC::constant>(e)) return value(GiNaC::evalf(e), variable_values, out);
  std::vector<double> args(e.nops());
  for (size_t i = 0; i < e.nops(); ++i)
    if (!value(e.op(i), variable_values, args[i])) return false;
  if (is_a<GiNaC::add>(e)) {
    out = 0;
    for (double a : args) out += a;
    return true;
  }
  if (is_a<GiNaC::mul>(e)) {
    out = 1;
    for (double a : args) out *= a;
    return true;
  }
  if (is_a<GiNaC::power>(e)) {
    out = std::pow(args[0], args[1]);
    return true;
  }
  if (is_a<GiNaC::function>(e) && args.size() == 1) {
    static const std::map<std::string, double (*)(double)> known = {
        {"sin", [](double x) { return std::sin(x); }},   {"cos", [](double x) { return std::cos(x); }},
        {"tan", [](double x) { return std::tan(x); }},   {"exp", [](double x) { return std::exp(x); }},
        {"log", [](double x) { return std::log(x); }},   {"abs", [](double x) { return std::abs(x); }},
        {"asin", [](double x) { return std::asin(x); }}, {"acos", [](double x) { return std::acos(x); }},
        {"atan", [](double x) { return std::atan(x); }}, {"sinh", [](double x) { return std::sinh(x); }},
        {"cosh", [](double x) { return std::cosh(x); }}, {"tanh", [](double x) { return std::tanh(x); }}};
    const auto it = known.find(ex_to<GiNaC::function>(e).get_name());
    if (it == known.end()) return false;
    out = it->second(args[0]);
    return true;
  }
  return false;
}

}  // namespace robomill::gen
