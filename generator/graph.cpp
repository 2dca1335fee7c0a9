#include "graph.hpp"

#include <cctype>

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
  for (size_t i = 0; i < variables_.size(); ++i)
    if (variables_[i].kind == VariableKind::parameter) parameter_mask_[i / 64] |= uint64_t(1) << (i % 64);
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

void Graph::symbols_in(const ex& e, std::vector<ex>& out) const {
  if (is_a<GiNaC::symbol>(e)) {
    for (const auto& s : out)
      if (s.is_equal(e)) return;
    out.push_back(e);
    return;
  }
  for (size_t i = 0; i < e.nops(); ++i) symbols_in(e.op(i), out);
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

ex Graph::hoist_functions(const ex& e, const std::string& hint) {
  if (e.nops() == 0) return e;
  Hoister h;
  h.f = [&](const ex& x) { return hoist_functions(x, hint); };
  ex mapped = e.map(h);
  if (!is_a<GiNaC::function>(mapped)) return mapped;
  const std::string fname = ex_to<GiNaC::function>(mapped).get_name();
  std::string name = fname + "_";
  if (mapped.nops() == 1 && is_a<GiNaC::symbol>(mapped.op(0)))
    name += name_of(mapped.op(0));
  else
    name += hint;
  return define(mapped, name);
}

ex Graph::define(const ex& e_in, const std::string& hint) {
  ex e;
  if (is_a<GiNaC::function>(e_in)) {
    Hoister h;
    h.f = [&](const ex& x) { return hoist_functions(x, hint); };
    e = e_in.map(h);
  } else {
    e = hoist_functions(e_in, hint);
  }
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

ex Graph::time_derivative(const ex& e) {
  if (is_a<GiNaC::numeric>(e)) return 0;
  std::vector<ex> syms;
  symbols_in(e, syms);
  ex result = 0;
  for (const auto& s : syms) {
    if (int v = variable_of(s); v >= 0) {
      const Variable& var = variables_[v];
      if (var.kind == VariableKind::time) {
        result += e.diff(var.symbol);
      } else if (var.kind == VariableKind::coordinate) {
        for (const auto& r : variables_)
          if (r.kind == VariableKind::rate && r.index == var.index) result += e.diff(var.symbol) * r.symbol;
      }
    } else if (int n = node_of(s); n >= 0 && !nodes_[n].constant) {
      ex dn = node_time_derivative(n);
      if (!dn.is_zero()) result += e.diff(ex_to<GiNaC::symbol>(s)) * dn;
    }
  }
  return result;
}

ex Graph::node_time_derivative(int n) {
  if (auto it = time_derivative_memo_.find(n); it != time_derivative_memo_.end()) return it->second;
  const ex definition = nodes_[n].definition;
  const std::string name = nodes_[n].name + "_dot";
  ex d = define(time_derivative(definition), name);
  time_derivative_memo_[n] = d;
  return d;
}

}  // namespace robomill::gen
