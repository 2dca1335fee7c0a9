#include "codegen.hpp"

#include <algorithm>
#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"

namespace robomill::gen {
using GiNaC::ex;
using GiNaC::ex_to;
using GiNaC::is_a;

namespace {

// Text of a model file (a name, a description, a file name) inside a C++ string literal: quotes,
// backslashes and every control character escaped (octal, so that no following digit joins the
// escape), so that no text ends the literal.
std::string string_literal_text(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7f || c == '?') {  // '?': no trigraph in any standard mode
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\%03o", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

// Text of a model file inside a // comment: on one line, never ending the line with a backslash
// (which would splice the next line into the comment), never ending a block comment. Control
// characters and backslashes are shown as \xHH.
std::string comment_text(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (c < 0x20 || c == 0x7f || c == '\\') {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else if (c == '/' && !out.empty() && out.back() == '*') {
      out += "\\x2f";
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

const std::set<std::string>& reserved_names() {
  static const std::set<std::string> names = {
      "q", "qd", "qdd", "u", "c", "p", "t", "M", "f", "Mqdd", "dfdq", "dfdqd", "dMqdd_dq", "dfdu", "energy",
      "position", "rotation", "velocity", "angular_velocity", "jacobian", "i", "std", "double",
      "int", "const", "auto", "return", "if", "else", "for", "while", "do", "switch", "case",
      "default", "break", "continue", "static", "struct", "class", "namespace", "new", "delete",
      "this", "true", "false", "void", "char", "float", "long", "short", "signed", "unsigned",
      "union", "enum", "goto", "sizeof", "typedef", "volatile", "register", "extern", "inline",
      "and", "or", "not", "xor", "bitand", "bitor", "compl", "asm", "try", "catch", "throw",
      "operator", "template", "typename", "private", "public", "protected", "friend", "virtual",
      "mutable", "explicit", "export", "using", "bool", "wchar_t", "NULL", "nullptr", "main",
      "primal_ready", "store_arrays"};
  return names;
}

std::string number(const GiNaC::numeric& x) {
  if (!x.is_real()) throw std::runtime_error("complex number in generated code");
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x.to_double());
  std::string s = buf;
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

class Printer {
 public:
  Printer(const Graph& g, OperationCount& ops) : g_(g), ops_(ops) {}

  std::string name(const ex& s) const {
    std::string n = sanitize(g_.name_of(s));
    return reserved_names().count(n) ? n + "_" : n;
  }

  // Precedence: 0 sum, 1 product, 2 atom.
  std::string print(const ex& e, int context = 0) {
    if (is_a<GiNaC::numeric>(e)) {
      std::string s = number(ex_to<GiNaC::numeric>(e));
      return (s[0] == '-' && context > 0) ? "(" + s + ")" : s;
    }
    if (is_a<GiNaC::symbol>(e)) return name(e);
    if (is_a<GiNaC::constant>(e)) return number(ex_to<GiNaC::numeric>(GiNaC::evalf(e)));
    if (is_a<GiNaC::add>(e)) {
      std::string s;
      const std::vector<ex> terms = g_.sorted_operands(e);
      for (size_t i = 0; i < terms.size(); ++i) {
        const ex& term = terms[i];
        bool negative = g_.is_negative_term(term);
        if (i == 0) {
          s += negative ? "-" + print(-term, 1) : print(term, 0);
        } else {
          ++ops_.additions;
          s += negative ? " - " + print(-term, 1) : " + " + print(term, 0);
        }
      }
      return context > 0 ? "(" + s + ")" : s;
    }
    if (is_a<GiNaC::mul>(e)) return print_mul(e, context);
    if (is_a<GiNaC::power>(e)) return print_power(e, context);
    if (is_a<GiNaC::function>(e)) return print_function(e);
    std::ostringstream what;
    what << e;
    throw std::runtime_error("cannot print expression " + what.str());
  }

 private:
  std::string print_mul(const ex& e, int context) {
    GiNaC::numeric coeff = 1;
    std::vector<ex> up, down;
    for (ex f : g_.sorted_operands(e)) {
      // a sum factor is printed with the sign a run-independent order gives it
      if (g_.leads_negative(f)) {
        coeff = -coeff;
        f = -f;
      } else if (is_a<GiNaC::power>(f) && g_.leads_negative(f.op(0)) && is_a<GiNaC::numeric>(f.op(1)) &&
                 ex_to<GiNaC::numeric>(f.op(1)).is_integer()) {
        if (ex_to<GiNaC::numeric>(f.op(1)).is_odd()) coeff = -coeff;
        f = GiNaC::power(-f.op(0), f.op(1));
      }
      if (is_a<GiNaC::numeric>(f)) {
        coeff *= ex_to<GiNaC::numeric>(f);
      } else if (is_a<GiNaC::power>(f) && is_a<GiNaC::numeric>(f.op(1)) &&
                 ex_to<GiNaC::numeric>(f.op(1)).is_negative()) {
        down.push_back(GiNaC::pow(f.op(0), -f.op(1)));
      } else {
        up.push_back(f);
      }
    }
    std::string s;
    bool negative = coeff.is_negative();
    if (negative) coeff = -coeff;
    if (!coeff.is_equal(1) || up.empty()) {
      s = number(coeff);
      if (!up.empty()) ++ops_.multiplications;
    }
    for (size_t i = 0; i < up.size(); ++i) {
      if (!s.empty() && i > 0) ++ops_.multiplications;
      s += (s.empty() ? "" : " * ") + print(up[i], 1);
    }
    if (!down.empty()) {
      ++ops_.divisions;
      std::string d;
      for (size_t i = 0; i < down.size(); ++i) {
        if (i > 0) ++ops_.multiplications;
        d += (i ? " * " : "") + print(down[i], 1);
      }
      s += " / " + (down.size() > 1 || is_a<GiNaC::mul>(down[0]) || is_a<GiNaC::power>(down[0]) ? "(" + d + ")" : d);
    }
    if (negative) s = "-" + (context > 0 ? "(" + s + ")" : s);
    return (negative && context > 0) ? "(" + s + ")" : (context > 1 ? "(" + s + ")" : s);
  }

  std::string print_power(const ex& e, int context) {
    const ex base = e.op(0), expo = e.op(1);
    if (is_a<GiNaC::numeric>(expo)) {
      const GiNaC::numeric n = ex_to<GiNaC::numeric>(expo);
      if (n.is_integer() && n.is_positive() && n.to_int() <= 4) {
        const int k = n.to_int();
        std::string b = print(base, 1), s = b;
        for (int i = 1; i < k; ++i) s += " * " + b;
        ops_.multiplications += k - 1;
        return context > 0 ? "(" + s + ")" : s;
      }
      if (n.is_integer() && n.is_negative() && n.to_int() >= -4) {
        ++ops_.divisions;
        return "(1.0 / " + print(GiNaC::pow(base, -expo), 1) + ")";
      }
      if (n.is_equal(GiNaC::numeric(1, 2))) {
        ++ops_.calls;
        return "std::sqrt(" + print(base) + ")";
      }
      if (n.is_equal(GiNaC::numeric(-1, 2))) {
        ++ops_.calls;
        ++ops_.divisions;
        return "(1.0 / std::sqrt(" + print(base) + "))";
      }
    }
    ++ops_.calls;
    return "std::pow(" + print(base) + ", " + print(expo) + ")";
  }

  std::string print_function(const ex& e) {
    const std::string fname = ex_to<GiNaC::function>(e).get_name();
    static const std::set<std::string> direct = {"sin", "cos", "tan", "exp", "log", "asin",
                                                 "acos", "atan", "sinh", "cosh", "tanh", "abs",
                                                 "atan2"};
    if (!direct.count(fname)) throw std::runtime_error("function " + fname + " has no C++ form here");
    ++ops_.calls;
    std::string s = "std::" + fname + "(";
    for (size_t i = 0; i < e.nops(); ++i) s += (i ? ", " : "") + print(e.op(i));
    return s + ")";
  }

  const Graph& g_;
  OperationCount& ops_;
};

struct Target {
  std::string array;  // where it goes, e.g. "M"
  int index;
  ex value;
};

// What one generated function becomes: the function itself and, when it is long, the parts it
// calls (each a function of its own, to be spread over translation units).
struct WrittenFunction {
  std::string text;                // the function (and nothing else)
  std::vector<std::string> parts;  // definitions of its parts, in call order
  std::vector<std::string> part_declarations;
  OperationCount primal_ops;    // split_primal: the operations of the parts a primal_ready call skips
  OperationCount optional_ops;  // the operations of the optional targets (see write)
};

// Above this many temporaries a function is cut into parts of about this size: GCC's register
// allocator is superlinear in the length of straight-line code (3.5 min and 3 GB for 60,000
// temporaries in one function at -O2), while parts of this size compile at -O2 in well under a
// second each. Values crossing a part boundary go through a per-thread workspace.
constexpr size_t part_temporaries = 400;
// Above this many stores (and workspace reads) the results are stored by functions of this size.
constexpr size_t store_chunk = 2000;

// One generated function: aliases for the variables and constants it reads, then the nodes it
// needs in graph order, then the assignments of its outputs.
class FunctionWriter {
 public:
  FunctionWriter(const Graph& g, const std::vector<int>& constant_slot) : g_(g), slot_(constant_slot) {}

  // split_primal (tangent code): the nodes that do not depend on the direction (dq, dqd) go first,
  // in parts of their own that the function skips when called with primal_ready = true: their
  // values are still in its workspace from the call before (same q, qd, qdd, u, t; same thread).
  //
  // `optional`: arrays (pointer arguments of the function) whose targets are computed and stored
  // only when every one of them is non-null, and with split_primal only by a call that computes the
  // primal nodes; the nodes only they need are computed under the same condition. For M and f in
  // the tangent code: one kinematics pass gives them and the Jacobians' primal nodes together.
  WrittenFunction write(const std::string& signature, const std::vector<Target>& targets,
                        const std::vector<std::pair<std::string, int>>& zero_fill, OperationCount& ops,
                        long& temporaries, bool split_primal = false, const std::vector<std::string>& optional = {}) {
    std::vector<char> needed(g_.nodes().size(), 0), needed_by_required(g_.nodes().size(), 0);
    std::set<int> variables;
    std::vector<int> constants;
    std::vector<ex> stack;
    std::vector<ex> syms;
    auto collect = [&](bool required_only, std::vector<char>& mark) {
      for (const auto& t : targets)
        if (!required_only || !is_optional(t.array, optional)) stack.push_back(t.value);
      while (!stack.empty()) {
        ex e = stack.back();
        stack.pop_back();
        syms.clear();
        g_.symbols_in(e, syms);
        for (const auto& s : syms) {
          if (int v = g_.variable_of(s); v >= 0) {
            variables.insert(v);
          } else if (int n = g_.node_of(s); n >= 0 && !mark[n]) {
            mark[n] = 1;
            if (g_.nodes()[n].constant) {
              if (!required_only) constants.push_back(n);
            } else {
              stack.push_back(g_.nodes()[n].definition);
            }
          }
        }
      }
    };
    collect(false, needed);
    if (!optional.empty()) collect(true, needed_by_required);
    std::vector<int> order, optional_order;  // optional_order: the nodes only the optional targets need
    for (size_t n = 0; n < g_.nodes().size(); ++n) {
      if (!needed[n] || g_.nodes()[n].constant) continue;
      (optional.empty() || needed_by_required[n] ? order : optional_order).push_back(static_cast<int>(n));
    }
    std::vector<Target> required_targets, optional_targets;
    for (const auto& t : targets) (is_optional(t.array, optional) ? optional_targets : required_targets).push_back(t);
    const auto fills = split_fill(zero_fill, optional);
    const ZeroFill &required_fill = fills.first, &optional_fill = fills.second;
    if (order.size() + optional_order.size() > part_temporaries)
      return write_in_parts(signature, targets, zero_fill, ops, temporaries, order, optional_order, split_primal,
                            optional);

    WrittenFunction result;
    Printer printer(g_, ops);
    Printer optional_printer(g_, result.optional_ops);
    std::ostringstream out;
    out << signature << " {\n";
    const bool uses_time = write_variable_aliases(out, printer, variables, "");
    std::sort(constants.begin(), constants.end());
    for (int n : constants)
      out << "  const double " << printer.name(g_.nodes()[n].symbol) << " = c[" << slot_[n] << "];\n";
    if (!uses_time && signature.find("double t,") != std::string::npos) out << "  (void)t;\n";
    if (split_primal) out << "  (void)primal_ready;  // short enough to be computed whole each time\n";
    for (const char* arg : {"q", "qd", "qdd", "u", "c", "dq", "dqd"}) {
      const std::string decl = std::string("* ") + arg + ",";
      const std::string decl_end = std::string("* ") + arg + ")";
      if (signature.find(decl) == std::string::npos && signature.find(decl_end) == std::string::npos) continue;
      bool used = false;
      for (int v : variables) used = used || kind_array(g_.variables()[v].kind) == arg;
      if (arg == std::string("c")) used = used || !constants.empty();
      if (!used) out << "  (void)" << arg << ";\n";
    }
    for (int n : order) {
      out << "  const double " << printer.name(g_.nodes()[n].symbol) << " = "
          << printer.print(g_.nodes()[n].definition) << ";\n";
      ++temporaries;
    }
    if (!optional_targets.empty()) {
      out << "  if (" << optional_guard(optional, false) << ") {\n";
      for (int n : optional_order) {
        out << "    const double " << printer.name(g_.nodes()[n].symbol) << " = "
            << optional_printer.print(g_.nodes()[n].definition) << ";\n";
        ++temporaries;
      }
      write_targets(out, optional_printer, optional_targets, optional_fill, "    ");
      out << "  }\n";
    }
    write_targets(out, printer, required_targets, required_fill);
    out << "}\n";
    result.text = out.str();
    return result;
  }

 private:
  static std::string kind_array(VariableKind kind) {
    switch (kind) {
      case VariableKind::coordinate: return "q";
      case VariableKind::rate: return "qd";
      case VariableKind::acceleration: return "qdd";
      case VariableKind::input: return "u";
      case VariableKind::parameter: return "c";
      case VariableKind::direction: return "dq";
      case VariableKind::direction_rate: return "dqd";
      case VariableKind::time: return "t";
    }
    return "";
  }

  // `prefix` is where the argument arrays are ("" for the function's own, "a." in a part).
  bool write_variable_aliases(std::ostringstream& out, const Printer& printer, const std::set<int>& variables,
                              const std::string& prefix, const std::string& indent = "  ") const {
    bool uses_time = false;
    for (int v : variables) {
      const auto& var = g_.variables()[v];
      const std::string n = printer.name(var.symbol);
      if (var.kind == VariableKind::time) {  // "t" is the argument's name, so the symbol prints as another
        uses_time = true;
        if (n != "t" || !prefix.empty()) out << indent << "const double " << n << " = " << prefix << "t;\n";
        continue;
      }
      out << indent << "const double " << n << " = " << prefix << kind_array(var.kind) << "[" << var.index << "];\n";
    }
    return uses_time;
  }

  void write_targets(std::ostringstream& out, Printer& printer, const std::vector<Target>& targets,
                     const std::vector<std::pair<std::string, int>>& zero_fill,
                     const std::string& indent = "  ") const {
    for (const auto& [array, size] : zero_fill)
      out << indent << "for (int i = 0; i < " << size << "; ++i) " << array << "[i] = 0.0;\n";
    for (const auto& t : targets) {
      if (t.value.is_zero() && !zero_fill.empty()) {
        bool filled = false;
        for (const auto& z : zero_fill) filled = filled || z.first == t.array;
        if (filled) continue;
      }
      out << indent << t.array << "[" << t.index << "] = " << printer.print(t.value) << ";\n";
    }
  }

  static bool is_optional(const std::string& array, const std::vector<std::string>& optional) {
    return std::find(optional.begin(), optional.end(), array) != optional.end();
  }
  using ZeroFill = std::vector<std::pair<std::string, int>>;
  // (required, optional) zero fills
  static std::pair<ZeroFill, ZeroFill> split_fill(const ZeroFill& zero_fill, const std::vector<std::string>& optional) {
    std::pair<ZeroFill, ZeroFill> split;
    for (const auto& z : zero_fill) (is_optional(z.first, optional) ? split.second : split.first).push_back(z);
    return split;
  }
  // The condition under which the optional targets are computed and stored.
  static std::string optional_guard(const std::vector<std::string>& optional, bool split_primal) {
    std::string s = split_primal ? "!primal_ready" : "";
    for (const auto& a : optional) s += (s.empty() ? "" : " && ") + a + " != nullptr";
    return s;
  }

  // Symbols an expression reads: variables, constant nodes, and the other nodes.
  void reads(const ex& e, std::set<int>& variables, std::set<int>& constants, std::set<int>& nodes) const {
    std::vector<ex> syms;
    g_.symbols_in(e, syms);
    for (const auto& s : syms) {
      if (int v = g_.variable_of(s); v >= 0)
        variables.insert(v);
      else if (int n = g_.node_of(s); n >= 0)
        (g_.nodes()[n].constant ? constants : nodes).insert(n);
    }
  }

  // What a part (or the stores) of a long function reads: the variables from its Arguments a, the
  // constant block from `constants_array` ("a.c" or "c"), the other nodes from the workspace w.
  void write_reads(std::ostringstream& out, const Printer& printer, const std::set<int>& variables,
                   const std::set<int>& constants, const std::set<int>& nodes, const std::vector<int>& slot,
                   const std::string& constants_array, const std::string& indent = "  ") const {
    write_variable_aliases(out, printer, variables, "a.", indent);
    for (int n : constants)
      out << indent << "const double " << printer.name(g_.nodes()[n].symbol) << " = " << constants_array << "[" << slot_[n] << "];\n";
    for (int n : nodes) out << indent << "const double " << printer.name(g_.nodes()[n].symbol) << " = w[" << slot[n] << "];\n";
  }

  WrittenFunction write_in_parts(const std::string& signature, const std::vector<Target>& targets,
                                 const std::vector<std::pair<std::string, int>>& zero_fill, OperationCount& ops,
                                 long& temporaries, std::vector<int> order, const std::vector<int>& optional_order,
                                 bool split_primal, const std::vector<std::string>& optional) {
    const std::string fname = signature.substr(5, signature.find('(') - 5);
    std::vector<int> part_of(g_.nodes().size(), -1);
    size_t count = 0, primal_parts = 0, optional_parts = 0;
    auto assign_parts = [&](size_t begin, size_t end) {  // order[begin, end) into parts of about part_temporaries
      if (begin == end) return size_t(0);
      const size_t parts = (end - begin + part_temporaries - 1) / part_temporaries;
      const size_t size = (end - begin + parts - 1) / parts;
      for (size_t i = begin; i < end; ++i) part_of[order[i]] = static_cast<int>(count + (i - begin) / size);
      count += parts;
      return parts;
    };
    std::vector<char> directional(g_.nodes().size(), 0);
    auto mark_directional = [&](int n) {
      std::set<int> variables, constants, nodes;
      reads(g_.nodes()[n].definition, variables, constants, nodes);
      bool d = false;
      for (int v : variables)
        d = d || g_.variables()[v].kind == VariableKind::direction || g_.variables()[v].kind == VariableKind::direction_rate;
      for (int m : nodes) d = d || directional[m];
      directional[n] = d;
    };
    // The optional nodes go after the required ones that the direction does not change: they read
    // no other node (the required nodes never read them), so the order stays topological.
    if (split_primal) {
      // graph order is topological, and a primal node reads no direction node: primal nodes first
      // keeps every node after what it reads
      for (int n : order) mark_directional(n);
      const size_t primal = size_t(
          std::stable_partition(order.begin(), order.end(), [&](int n) { return !directional[n]; }) - order.begin());
      for (int n : optional_order) {
        mark_directional(n);
        if (directional[n]) throw std::logic_error("an optional target of " + fname + " depends on the direction");
      }
      order.insert(order.begin() + primal, optional_order.begin(), optional_order.end());
      primal_parts = assign_parts(0, primal);
      optional_parts = assign_parts(primal, primal + optional_order.size());
      assign_parts(primal + optional_order.size(), order.size());
    } else {
      const size_t required = order.size();
      order.insert(order.end(), optional_order.begin(), optional_order.end());
      assign_parts(0, required);
      optional_parts = assign_parts(required, order.size());
    }
    // parts [first_optional, first_optional + optional_parts) compute the optional nodes
    const size_t first_optional = split_primal ? primal_parts : count - optional_parts;
    // A node read outside its part gets a workspace slot.
    std::vector<int> slot(g_.nodes().size(), -1);
    int slots = 0;
    std::vector<std::set<int>> part_variables(count), part_constants(count), part_inputs(count);
    std::set<int> crosses_final;  // the nodes the stores read
    for (int n : order) {
      std::set<int> nodes;
      const int k = part_of[n];
      reads(g_.nodes()[n].definition, part_variables[k], part_constants[k], nodes);
      for (int m : nodes)
        if (part_of[m] != k) part_inputs[k].insert(m);
    }
    std::set<int> final_variables, final_constants, final_nodes;
    std::set<int> optional_variables, optional_constants, optional_nodes;  // what only the optional stores read
    for (const auto& t : targets)
      if (!is_optional(t.array, optional)) reads(t.value, final_variables, final_constants, final_nodes);
    for (const auto& t : targets)
      if (is_optional(t.array, optional)) reads(t.value, optional_variables, optional_constants, optional_nodes);
    for (int v : final_variables) optional_variables.erase(v);
    for (int m : final_constants) optional_constants.erase(m);
    for (int m : final_nodes) optional_nodes.erase(m);
    for (int m : optional_nodes) crosses_final.insert(m);
    for (int m : final_nodes) crosses_final.insert(m);
    std::vector<char> crosses(g_.nodes().size(), 0);
    for (const auto& in : part_inputs)
      for (int m : in) crosses[m] = 1;
    for (int m : crosses_final) crosses[m] = 1;
    for (int n : order)
      if (crosses[n]) slot[n] = slots++;

    WrittenFunction result;
    Printer printer(g_, ops);
    Printer primal_printer(g_, result.primal_ops);
    Printer optional_printer(g_, result.optional_ops);
    for (size_t k = 0; k < count; ++k) {
      const bool optional_part = k >= first_optional && k < first_optional + optional_parts;
      Printer& part_printer = optional_part ? optional_printer : k < primal_parts ? primal_printer : printer;
      const std::string head = "void " + fname + "_part" + std::to_string(k + 1) + "(const Arguments& a, double* w)";
      result.part_declarations.push_back(head + ";");
      std::ostringstream out;
      out << head << " {\n";
      write_reads(out, printer, part_variables[k], part_constants[k], part_inputs[k], slot, "a.c");
      for (int n : order) {
        if (part_of[n] != static_cast<int>(k)) continue;
        const std::string name = printer.name(g_.nodes()[n].symbol);
        out << "  const double " << name << " = " << part_printer.print(g_.nodes()[n].definition) << ";\n";
        if (slot[n] >= 0) out << "  w[" << slot[n] << "] = " << name << ";\n";
        ++temporaries;
      }
      out << "}\n";
      result.parts.push_back(out.str());
    }
    const std::string guard = optional_guard(optional, split_primal);
    auto call_parts = [&](std::ostringstream& out, size_t begin, size_t end, const std::string& indent) {
      for (size_t k = begin; k < end; ++k) out << indent << fname << "_part" << k + 1 << "(a, w);\n";
    };
    std::ostringstream out;
    out << signature << " {\n"
        << "  // " << order.size() << " temporaries in " << count << " parts; " << slots
        << " of them cross a part boundary through the workspace.\n"
        << "  static thread_local std::vector<double> workspace;\n"
        << "  workspace.resize(" << std::max(slots, 1) << ");\n"
        << "  double* w = workspace.data();\n"
        << "  const Arguments a{" << argument_or_null(signature, "c") << ", " << (signature.find("double t,") != std::string::npos ? "t" : "0.0");
    for (const char* arg : {"q", "qd", "qdd", "u", "dq", "dqd"}) out << ", " << argument_or_null(signature, arg);
    out << "};\n";
    if (primal_parts > 0) {
      out << "  if (!primal_ready) {  // parts 1-" << primal_parts << ": the nodes the direction does not change\n";
      call_parts(out, 0, primal_parts, "    ");
      out << "  }\n";
    } else if (split_primal) {
      out << "  (void)primal_ready;\n";
    }
    if (optional_parts > 0) {
      out << "  if (" << guard << ") {  // part" << (optional_parts > 1 ? "s " : " ") << first_optional + 1;
      if (optional_parts > 1) out << "-" << first_optional + optional_parts;
      out << ": the nodes only the optional results need\n";
      call_parts(out, first_optional, first_optional + optional_parts, "    ");
      out << "  }\n";
    }
    call_parts(out, primal_parts, first_optional, "  ");
    call_parts(out, first_optional + optional_parts, count, "  ");
    // The stores of the results: when long, in functions of their own too (GCC is as slow on
    // 30,000 plain loads and stores in one function as on arithmetic: a 147-coordinate M).
    std::vector<Target> stores, optional_stores;
    for (const auto& t : targets) {
      bool filled = false;
      if (t.value.is_zero())
        for (const auto& z : zero_fill) filled = filled || z.first == t.array;
      if (!filled) (is_optional(t.array, optional) ? optional_stores : stores).push_back(t);
    }
    const auto fills = split_fill(zero_fill, optional);
    const ZeroFill &required_fill = fills.first, &optional_fill = fills.second;
    if (stores.size() + optional_stores.size() + crosses_final.size() <= store_chunk) {
      write_reads(out, printer, final_variables, final_constants, final_nodes, slot, "c");
      if (!optional_stores.empty() || !optional_fill.empty()) {
        out << "  if (" << guard << ") {\n";
        write_reads(out, printer, optional_variables, optional_constants, optional_nodes, slot, "c", "    ");
        write_targets(out, optional_printer, optional_stores, optional_fill, "    ");
        out << "  }\n";
      }
      write_targets(out, printer, stores, required_fill);
      out << "}\n";
      result.text = out.str();
      return result;
    }
    int store_functions = 0;
    // `guarded`: inside the optional targets' condition, in a block of its own
    auto write_store_functions = [&](const std::vector<Target>& group, Printer& group_printer, bool guarded) {
      if (group.empty()) return;
      const std::string indent = guarded ? "    " : "  ";
      std::vector<std::string> arrays;  // the result arrays, in order of first store
      for (const auto& t : group)
        if (std::find(arrays.begin(), arrays.end(), t.array) == arrays.end()) arrays.push_back(t.array);
      const std::string inner = guarded ? indent + "  " : indent;
      if (guarded) out << indent << "{\n";
      out << inner << "double* const store_arrays[] = {";
      for (size_t i = 0; i < arrays.size(); ++i) out << (i ? ", " : "") << arrays[i];
      out << "};\n";
      const size_t chunks = (group.size() + store_chunk - 1) / store_chunk;
      const size_t per_chunk = (group.size() + chunks - 1) / chunks;
      for (size_t k = 0; k < chunks; ++k) {
        const std::vector<Target> chunk(group.begin() + k * per_chunk,
                                        group.begin() + std::min(group.size(), (k + 1) * per_chunk));
        std::set<int> variables, constants, nodes;
        for (const auto& t : chunk) reads(t.value, variables, constants, nodes);
        const std::string head = "void " + fname + "_store" + std::to_string(++store_functions) +
                                 "(const Arguments& a, const double* w, double* const* store_arrays)";
        result.part_declarations.push_back(head + ";");
        std::ostringstream part;
        part << head << " {\n  (void)a;\n  (void)w;\n";
        for (size_t i = 0; i < arrays.size(); ++i) {
          bool used = false;
          for (const auto& t : chunk) used = used || t.array == arrays[i];
          if (used) part << "  double* const " << arrays[i] << " = store_arrays[" << i << "];\n";
        }
        write_reads(part, printer, variables, constants, nodes, slot, "a.c");
        write_targets(part, group_printer, chunk, {});
        part << "}\n";
        result.parts.push_back(part.str());
        out << inner << fname << "_store" << store_functions << "(a, w, store_arrays);\n";
      }
      if (guarded) out << indent << "}\n";
    };
    if (!optional_stores.empty() || !optional_fill.empty()) {
      out << "  if (" << guard << ") {\n";
      write_targets(out, optional_printer, {}, optional_fill, "    ");
      write_store_functions(optional_stores, optional_printer, true);
      out << "  }\n";
    }
    write_targets(out, printer, {}, required_fill);
    write_store_functions(stores, printer, false);
    out << "}\n";
    result.text = out.str();
    return result;
  }

  static std::string argument_or_null(const std::string& signature, const std::string& arg) {
    const bool present = signature.find("* " + arg + ",") != std::string::npos ||
                         signature.find("* " + arg + ")") != std::string::npos;
    return present ? arg : "nullptr";
  }

  const Graph& g_;
  const std::vector<int>& slot_;
};

std::string quoted_list(const std::vector<std::string>& names) {
  std::string s = "{";
  for (size_t i = 0; i < names.size(); ++i) s += (i ? ", \"" : "\"") + string_literal_text(names[i]) + "\"";
  if (names.empty()) s += "nullptr";
  return s + "}";
}
std::string int_list(const std::vector<int>& v) {
  std::string s = "{";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  if (v.empty()) s += "0";
  return s + "}";
}
std::string number_list(const std::vector<double>& v) {
  std::string s = "{";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + number(GiNaC::numeric(v[i]));
  if (v.empty()) s += "0.0";
  return s + "}";
}

}  // namespace

GeneratedSource generate_sources(const Equations& eq, const std::string& source_label,
                                 const std::string& source_hash, CodeStatistics& stats, int translation_units) {
  const Graph& g = eq.graph;
  const int n = eq.n, nu = static_cast<int>(eq.u.size()), np = static_cast<int>(eq.p.size());
  const int nout = static_cast<int>(eq.outputs.size());

  // Constant block: the parameters, then every parameter-only node that some function reads.
  std::vector<int> slot(g.nodes().size(), -1);
  int n_constants = np;
  for (size_t k = 0; k < g.nodes().size(); ++k)
    if (g.nodes()[k].constant) slot[k] = n_constants++;

  auto targets = [](const std::string& array, const std::vector<ex>& values) {
    std::vector<Target> t;
    for (size_t i = 0; i < values.size(); ++i) t.push_back({array, static_cast<int>(i), values[i]});
    return t;
  };
  FunctionWriter writer(g, slot);
  std::ostringstream body;
  long temporaries = 0;

  // constants(): written with explicit node list (all constant nodes, in order).
  {
    Printer printer(g, stats.constants);
    std::ostringstream out;
    out << "void constants(const double* p, double* c) {\n";
    for (int i = 0; i < np; ++i) out << "  c[" << i << "] = p[" << i << "];\n";
    for (int i = 0; i < np; ++i) out << "  [[maybe_unused]] const double " << printer.name(eq.p[i]) << " = p[" << i << "];\n";
    for (size_t k = 0; k < g.nodes().size(); ++k) {
      if (!g.nodes()[k].constant) continue;
      out << "  const double " << printer.name(g.nodes()[k].symbol) << " = " << printer.print(g.nodes()[k].definition)
          << ";\n  c[" << slot[k] << "] = " << printer.name(g.nodes()[k].symbol) << ";\n";
    }
    if (np == 0) out << "  (void)p;\n";
    if (n_constants == 0) out << "  (void)c;\n";
    out << "}\n";
    body << "// Parameter-only quantities, once per parameter set.\n" << out.str() << "\n";
  }

  // check_values(): the quantities the parameter checks read (robomill/model_abi.h), written from
  // the model file's expressions over the parameters.
  std::string check_tables;
  if (!eq.checks.empty()) {
    OperationCount uncounted;
    Printer printer(g, uncounted);
    std::ostringstream out;
    out << "// The quantities of the parameters that the model's structure constrains, for the runtime's\n"
        << "// check of the parameter values of a run (see check_descriptions).\n"
        << "void check_values(const double* p, double* v) {\n";
    for (int i = 0; i < np; ++i) out << "  [[maybe_unused]] const double " << printer.name(eq.p[i]) << " = p[" << i << "];\n";
    int k = 0;
    std::vector<std::string> kinds, descriptions, offsets{"0"}, parameters;
    for (const auto& c : eq.checks) {
      for (const auto& v : c.values) out << "  v[" << k++ << "] = " << printer.print(v) << ";\n";
      kinds.push_back(std::to_string(int(c.kind)));
      descriptions.push_back(c.what);
      for (int i : c.parameters) parameters.push_back(std::to_string(i));
      offsets.push_back(std::to_string(parameters.size()));
    }
    out << "}\n";
    auto list = [](const std::vector<std::string>& v) {
      std::string s;
      for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
      return "{" + s + "}";
    };
    body << out.str() << "\n";
    check_tables = "const int check_kinds[] = " + list(kinds) + ";\n" +
                   "const char* const check_descriptions[] = " + quoted_list(descriptions) + ";\n" +
                   "const int check_parameter_offsets[] = " + list(offsets) + ";\n" +
                   "const int check_parameters[] = " + list(parameters) + ";\n\n";
  }

  std::vector<Target> dyn = targets("M", eq.mass_matrix);
  for (auto& t : targets("f", eq.forces)) dyn.push_back(t);
  std::vector<WrittenFunction> written;
  auto keep = [&](WrittenFunction f) {
    written.push_back(f);
    return f.text;
  };
  std::string dynamics = keep(writer.write(
      "void dynamics(const double* c, double t, const double* q, const double* qd, const double* u, "
      "double* M, double* f)",
      dyn, {{"M", n * n}}, stats.dynamics, temporaries));

  // The Newton residual's two terms without M: an iteration with a kept matrix needs no more.
  // (The body-by-body formulation has no pass for M qdd: there the runtime multiplies.)
  std::vector<Target> residual_targets = targets("Mqdd", eq.mass_times_acceleration);
  for (auto& t : targets("f", eq.forces)) residual_targets.push_back(t);
  // Written only where it is cheaper than M + f and the product (2 n^2): on a short chain M is
  // a handful of entries (planar3r_rigid: 380 operations against 328 + 18).
  OperationCount residual_ops;
  long residual_temporaries = 0;
  WrittenFunction residual_function = writer.write(
      "void mass_times_acceleration(const double* c, double t, const double* q, const double* qd, const double* qdd, "
      "const double* u, double* Mqdd, double* f)",
      residual_targets, {}, residual_ops, residual_temporaries);
  const bool has_residual = !eq.mass_times_acceleration.empty() &&
                            residual_ops.total() < stats.dynamics.total() + 2L * n * n;
  std::string residual;
  if (has_residual) {
    residual = keep(residual_function);
    stats.residual = residual_ops;
    temporaries += residual_temporaries;
  }

  std::string jacobians, fused;  // fused: the symbolic code's dynamics_and_jacobians (the tangent
                                 // code's is written with its Jacobians)
  bool has_fused = false;
  if (eq.difference_jacobians) {
    // Central differences of dynamics(): no Jacobian code to generate or compile.
    OperationCount input_ops;
    jacobians = keep(writer.write("void input_jacobian(const double* c, double t, const double* q, const double* qd, "
                                  "const double* u, double* dfdu)",
                                  targets("dfdu", eq.dforces_du), {{"dfdu", n * nu}}, input_ops, temporaries));
    const std::string N = std::to_string(n), N2 = std::to_string(n * n);
    jacobians +=
        "\n// The Jacobians by central differences of dynamics() (" + N + " coordinates" +
        (n > difference_jacobian_threshold
             ? ": above " + std::to_string(difference_jacobian_threshold) + ", tangent code would be three times\n"
               "// the code of M + f to compile"
             : std::string(", as asked for (robomill-gen --jacobians)")) +
        "). Step for a coordinate h = cbrt(eps) max(1, |q|): truncation (h^2)\n"
        "// and round-off (eps / h) errors both about 1e-11 of the scale. For a rate h = 1e-3 max(1, |qd|): f is\n"
        "// quadratic in the rates (velocity products) or linear (dampers, motors), where central\n"
        "// differences are exact for any step, so the longer step only cuts the round-off of the stiff\n"
        "// elastic forces. The step actually taken (x + h - x) is what divides.\n"
        "void jacobians(const double* c, double t, const double* q, const double* qd, const double* qdd, "
        "const double* u, double* dfdq, double* dfdqd, double* dMqdd_dq, double* dfdu) {\n"
        "  static thread_local std::vector<double> w(2 * (" + N + " + " + N2 + " + " + N + "));\n"
        "  double* qs = w.data();\n  double* qds = qs + " + N + ";\n  double* Mp = qds + " + N + ";\n"
        "  double* fp = Mp + " + N2 + ";\n  double* Mm = fp + " + N + ";\n  double* fm = Mm + " + N2 + ";\n"
        "  for (int i = 0; i < " + N + "; ++i) qs[i] = q[i], qds[i] = qd[i];\n"
        "  for (int side = 0; side < 2; ++side) {  // 0: coordinates, 1: rates\n"
        "    double* x = side == 0 ? qs : qds;\n"
        "    double* d = side == 0 ? dfdq : dfdqd;\n"
        "    for (int k = 0; k < " + N + "; ++k) {\n"
        "      const double x0 = x[k];\n"
        "      const double h = (side == 0 ? 6.0554544523933395e-06 : 1e-3) * (std::fabs(x0) > 1.0 ? std::fabs(x0) : 1.0);\n"
        "      x[k] = x0 + h;\n      const double step_up = x[k] - x0;\n"
        "      dynamics(c, t, qs, qds, u, Mp, fp);\n"
        "      x[k] = x0 - h;\n      const double step_down = x0 - x[k];\n"
        "      dynamics(c, t, qs, qds, u, Mm, fm);\n"
        "      x[k] = x0;\n"
        "      const double s = 1.0 / (step_up + step_down);\n"
        "      for (int j = 0; j < " + N + "; ++j) d[j + " + N + " * k] = (fp[j] - fm[j]) * s;\n"
        "      if (side == 1) continue;  // M does not depend on the rates\n"
        "      for (int j = 0; j < " + N + "; ++j) {\n"
        "        double m = 0.0;\n"
        "        for (int l = 0; l < " + N + "; ++l) m += (Mp[j + " + N + " * l] - Mm[j + " + N + " * l]) * qdd[l];\n"
        "        dMqdd_dq[j + " + N + " * k] = m * s;\n"
        "      }\n"
        "    }\n"
        "  }\n"
        "  input_jacobian(c, t, q, qd, u, dfdu);\n}\n";
    const long evaluations = 4L * n;
    const long n3 = long(n) * n * n;
    stats.jacobians.additions = evaluations * stats.dynamics.additions + 2 * n3 + 2L * n * n + input_ops.additions;
    stats.jacobians.multiplications =
        evaluations * stats.dynamics.multiplications + n3 + 3L * n * n + input_ops.multiplications;
    stats.jacobians.divisions = evaluations * stats.dynamics.divisions + 2L * n + input_ops.divisions;
    stats.jacobians.calls = evaluations * (stats.dynamics.calls + 1) + input_ops.calls;
  } else if (!eq.tangent_jacobians) {
    std::vector<Target> jac = targets("dfdq", eq.dforces_dq);
    for (auto& t : targets("dfdqd", eq.dforces_dqd)) jac.push_back(t);
    for (auto& t : targets("dMqdd_dq", eq.dMqdd_dq)) jac.push_back(t);
    for (auto& t : targets("dfdu", eq.dforces_du)) jac.push_back(t);
    // One pass for M, f and the Jacobians: the nodes they share are computed once. jacobians()
    // calls it (the M and f it also gets cost little next to the Jacobians), so the Jacobian
    // code is written, and compiled, once; it is written alone only to count its operations.
    std::vector<Target> all = dyn;
    all.insert(all.end(), jac.begin(), jac.end());
    OperationCount fused_ops;
    has_fused = true;
    fused = keep(writer.write(
        "void dynamics_and_jacobians(const double* c, double t, const double* q, const double* qd, const double* qdd, "
        "const double* u, double* M, double* f, double* dfdq, double* dfdqd, double* dMqdd_dq, double* dfdu)",
        all, {{"M", n * n}, {"dfdq", n * n}, {"dfdqd", n * n}, {"dMqdd_dq", n * n}, {"dfdu", n * nu}}, fused_ops,
        temporaries));
    long uncounted = 0;
    writer.write("void jacobians(const double* c, double t, const double* q, const double* qd, const double* qdd, "
                 "const double* u, double* dfdq, double* dfdqd, double* dMqdd_dq, double* dfdu)",
                 jac, {{"dfdq", n * n}, {"dfdqd", n * n}, {"dMqdd_dq", n * n}, {"dfdu", n * nu}}, stats.jacobians,
                 uncounted);
    const std::string N2 = std::to_string(n * n), N = std::to_string(n);
    jacobians = "void jacobians(const double* c, double t, const double* q, const double* qd, const double* qdd, "
                "const double* u, double* dfdq, double* dfdqd, double* dMqdd_dq, double* dfdu) {\n"
                "  double M[" + N2 + "], f[" + N + "];\n"
                "  dynamics_and_jacobians(c, t, q, qd, qdd, u, M, f, dfdq, dfdqd, dMqdd_dq, dfdu);\n}\n";
  } else {
    // Forward mode: one tangent evaluation per column of the Jacobians.
    OperationCount tangent_ops, input_ops;
    std::vector<Target> tan = targets("df", eq.tangent_forces);
    for (auto& t : targets("dMqdd", eq.tangent_Mqdd)) tan.push_back(t);
    // M and f are optional targets of the first column's call: the fused entry point gets them
    // from the kinematics pass that the Jacobians need anyway.
    for (const auto& t : dyn) tan.push_back(t);
    // The nodes the direction does not change (the kinematics and most of the dynamics) are
    // computed by the first column's call only: one primal pass per Newton matrix.
    const WrittenFunction tangent = writer.write(
        "void tangent(const double* c, double t, const double* q, const double* qd, const double* qdd, "
        "const double* u, const double* dq, const double* dqd, double* df, double* dMqdd, double* M, double* f, "
        "bool primal_ready)",
        tan, {{"M", n * n}}, tangent_ops, temporaries, true, {"M", "f"});
    jacobians = "// d f and d(M qdd) along the direction (dq, dqd): forward-mode derivative of dynamics(); with\n"
                "// primal_ready, the nodes that do not depend on the direction are those of the call before.\n"
                "// M and f, when both are given, as dynamics() gives them (by a call without primal_ready).\n" +
                keep(tangent) + "\n" +
                keep(writer.write("void input_jacobian(const double* c, double t, const double* q, const double* qd, "
                             "const double* u, double* dfdu)",
                             targets("dfdu", eq.dforces_du), {{"dfdu", n * nu}}, input_ops, temporaries));
    const std::string N = std::to_string(n);
    jacobians += "\n// The Jacobians, and M and f when M is given, from one kinematics pass (the first column's).\n"
                 "void dynamics_and_jacobians(const double* c, double t, const double* q, const double* qd, "
                 "const double* qdd, const double* u, double* M, double* f, double* dfdq, double* dfdqd, "
                 "double* dMqdd_dq, double* dfdu) {\n"
                 "  double dq[" + N + "] = {}, dqd[" + N + "] = {}, unused[" + N + "];\n"
                 "  for (int k = 0; k < " + N + "; ++k) {\n"
                 "    dq[k] = 1.0;\n"
                 "    tangent(c, t, q, qd, qdd, u, dq, dqd, dfdq + " + N + " * k, dMqdd_dq + " + N + " * k, "
                 "k == 0 ? M : nullptr, k == 0 ? f : nullptr, k > 0);\n"
                 "    dq[k] = 0.0;\n"
                 "    dqd[k] = 1.0;\n"
                 "    tangent(c, t, q, qd, qdd, u, dq, dqd, dfdqd + " + N + " * k, unused, nullptr, nullptr, true);\n"
                 "    dqd[k] = 0.0;\n"
                 "  }\n"
                 "  input_jacobian(c, t, q, qd, u, dfdu);\n}\n\n"
                 "void jacobians(const double* c, double t, const double* q, const double* qd, const double* qdd, "
                 "const double* u, double* dfdq, double* dfdqd, double* dMqdd_dq, double* dfdu) {\n"
                 "  dynamics_and_jacobians(c, t, q, qd, qdd, u, nullptr, nullptr, dfdq, dfdqd, dMqdd_dq, dfdu);\n}\n";
    has_fused = true;
    const OperationCount& primal = tangent.primal_ops;  // once; tangent_ops: each of the 2n columns
    stats.jacobians.additions = primal.additions + 2 * n * tangent_ops.additions + input_ops.additions;
    stats.jacobians.multiplications = primal.multiplications + 2 * n * tangent_ops.multiplications + input_ops.multiplications;
    stats.jacobians.divisions = primal.divisions + 2 * n * tangent_ops.divisions + input_ops.divisions;
    stats.jacobians.calls = primal.calls + 2 * n * tangent_ops.calls + input_ops.calls;
  }

  std::string energy = keep(writer.write(
      "void energy(const double* c, double t, const double* q, const double* qd, double* energy)",
      {{"energy", 0, eq.kinetic_energy}, {"energy", 1, eq.potential_energy}}, {}, stats.energy,
      temporaries));

  std::vector<Target> out;
  for (int k = 0; k < nout; ++k) {
    const auto& o = eq.outputs[k];
    for (int i = 0; i < 3; ++i) {
      out.push_back({"position", 3 * k + i, o.position[i]});
      out.push_back({"velocity", 3 * k + i, o.velocity[i]});
      out.push_back({"angular_velocity", 3 * k + i, o.angular_velocity[i]});
    }
    for (int i = 0; i < 9; ++i) out.push_back({"rotation", 9 * k + i, o.rotation[i]});
    for (int i = 0; i < 6 * n; ++i) out.push_back({"jacobian", 6 * n * k + i, o.jacobian[i]});
  }
  std::string outputs = keep(writer.write(
      "void outputs(const double* c, double t, const double* q, const double* qd, double* position, "
      "double* rotation, double* velocity, double* angular_velocity, double* jacobian)",
      out, {{"jacobian", 6 * n * nout}}, stats.outputs, temporaries));
  if (nout == 0) {
    // Nothing to write: keep the signature, silence unused arguments.
    outputs = "void outputs(const double* c, double t, const double* q, const double* qd, double* position, "
              "double* rotation, double* velocity, double* angular_velocity, double* jacobian) {\n"
              "  (void)c; (void)t; (void)q; (void)qd; (void)position; (void)rotation; (void)velocity;\n"
              "  (void)angular_velocity; (void)jacobian;\n}\n";
  }
  // Every frame's pose, for a replay of the motion (robomill replay); read at the output rate only.
  const int nframes = static_cast<int>(eq.frames.size());
  std::vector<Target> poses;
  std::vector<std::string> frame_names;
  std::vector<int> frame_parents;
  for (int k = 0; k < nframes; ++k) {
    const auto& f = eq.frames[k];
    for (int i = 0; i < 3; ++i) poses.push_back({"position", 3 * k + i, f.position[i]});
    for (int i = 0; i < 9; ++i) poses.push_back({"rotation", 9 * k + i, f.rotation[i]});
    poses.push_back({"rest_length", k, f.rest_length});
    frame_names.push_back(f.name);
    frame_parents.push_back(f.parent);
  }
  std::string frames = keep(writer.write(
      "void frames(const double* c, double t, const double* q, double* position, double* rotation, double* rest_length)",
      poses, {}, stats.frames, temporaries));
  if (nframes == 0)
    frames = "void frames(const double* c, double t, const double* q, double* position, double* rotation, "
             "double* rest_length) {\n  (void)c; (void)t; (void)q; (void)position; (void)rotation; (void)rest_length;\n}\n";
  stats.temporaries = temporaries;

  std::vector<std::string> coordinate_names, input_names, parameter_names, output_names;
  std::vector<double> q0, qd0, p0;
  for (const auto& c : eq.spec.coordinates) {
    coordinate_names.push_back(c.name);
    q0.push_back(c.initial);
    qd0.push_back(c.rate);
  }
  for (const auto& u : eq.spec.inputs) input_names.push_back(u.text);
  for (const auto& p : eq.spec.parameters) {
    parameter_names.push_back(p.name);
    p0.push_back(p.value);
  }
  for (const auto& o : eq.outputs) output_names.push_back(o.name);

  // Parts: in this file, or spread over the other translation units by size (greedy, in order).
  // This file starts with what it holds anyway (the functions' own bodies, the constants), so
  // that the units compile in about the same time.
  std::vector<std::string> parts;
  std::string declarations, local_parts;
  size_t own_text = body.str().size();
  for (const auto& f : written) {
    parts.insert(parts.end(), f.parts.begin(), f.parts.end());
    for (const auto& d : f.part_declarations) declarations += d + "\n";
    own_text += f.text.size();
  }
  std::vector<std::string> extra(std::max(translation_units, 1) - 1);
  {
    std::vector<size_t> load(extra.size() + 1, 0);
    load[0] = own_text;
    for (const auto& part : parts) {
      size_t u = 0;
      for (size_t k = 1; k < load.size(); ++k)
        if (load[k] < load[u]) u = k;
      load[u] += part.size();
      (u == 0 ? local_parts : extra[u - 1]) += "\n" + part;
    }
  }
  const std::string arguments =
      "// What a part of a long function reads (its workspace w carries the values between parts).\n"
      "struct Arguments {\n  const double* c;\n  double t;\n  const double *q, *qd, *qdd, *u, *dq, *dqd;\n};\n";
  if (!declarations.empty()) declarations += "\n";

  auto line = [](const std::string& label, const OperationCount& c) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "//   %-22s %7ld  (%ld +, %ld *, %ld /, %ld calls)\n", label.c_str(), c.total(),
                  c.additions, c.multiplications, c.divisions, c.calls);
    return std::string(buf);
  };
  const std::string& name = eq.spec.name;
  std::ostringstream file;
  file << "// Equations of motion of the model '" << name << "', generated by robomill-gen " << ROBOMILL_VERSION
       << ".\n// Do not edit: edit the model file and rebuild (or run `robomill generate`).\n//\n"
       << "// model file:        " << comment_text(source_label) << "\n"
       << "// model file sha256: " << source_hash << "\n"
       << "// generator version: " << ROBOMILL_VERSION << "\n"
       << "// degrees of freedom: " << n << "; inputs: " << nu << "; parameters: " << np
       << "; output frames: " << nout << "\n";
  if (!eq.spec.description.empty()) file << "// description: " << comment_text(eq.spec.description) << "\n";
  file << "// M(q, t) qdd = f(q, qd, t, u); arrays column-major; c = constants(p).\n"
       << "// operation count per evaluation:\n"
       << line("dynamics (M and f)", stats.dynamics)
       << (has_residual ? line("M qdd and f (no M)", stats.residual) : std::string())
       << line("jacobians", stats.jacobians)
       << line("energy", stats.energy) << line("outputs", stats.outputs) << line("frames (replay)", stats.frames)
       << line("constants (once)", stats.constants) << "// named temporaries: " << temporaries
       << "; constant block: " << n_constants << " values\n\n"
       << (parts.empty() ? "" : "// Long functions are cut into parts (about " + std::to_string(part_temporaries) +
                                    " temporaries each, so that GCC compiles them at -O2 in\n// seconds)" +
                                    (extra.empty() ? "" : ", spread over this file and " + std::to_string(extra.size()) +
                                                              " more translation units (" + name + "_2.cpp, ...)") +
                                    ".\n")
       << "#include <cmath>\n" << (parts.empty() && !eq.difference_jacobians ? "" : "#include <vector>\n") << "\n#include \"robomill/model_abi.h\"\n\n"
       << "namespace " << name << "_equations {\n" << (parts.empty() ? "" : arguments + declarations + local_parts)
       << "namespace {\n\n"
       << body.str() << dynamics << "\n" << (residual.empty() ? "" : residual + "\n") << (fused.empty() ? "" : fused + "\n") << jacobians << "\n" << energy << "\n" << outputs << "\n" << frames << "\n"
       << "const char* const coordinate_names[] = " << quoted_list(coordinate_names) << ";\n"
       << "const double initial_q[] = " << number_list(q0) << ";\n"
       << "const double initial_qd[] = " << number_list(qd0) << ";\n"
       << "const char* const input_names[] = " << quoted_list(input_names) << ";\n"
       << "const char* const parameter_names[] = " << quoted_list(parameter_names) << ";\n"
       << "const double parameter_defaults[] = " << number_list(p0) << ";\n"
       << "const char* const output_names[] = " << quoted_list(output_names) << ";\n"
       << "const char* const frame_names[] = " << quoted_list(frame_names) << ";\n"
       << "const int frame_parents[] = " << int_list(frame_parents) << ";\n\n"
       << check_tables << "\n"
       << "const robomill_model_desc description = {\n"
       << "    ROBOMILL_ABI_VERSION, \"" << name << "\", \"" << source_hash << "\", \"" << ROBOMILL_VERSION << "\",\n"
       << "    " << n << ", " << nu << ", " << np << ", " << n_constants << ", " << nout << ",\n"
       << "    coordinate_names, initial_q, initial_qd, input_names, parameter_names, parameter_defaults,\n"
       << "    output_names, constants, dynamics, jacobians, energy, outputs, "
       << (has_fused ? "dynamics_and_jacobians" : "nullptr") << ",\n"
       << "    " << nframes << ", frame_names, frame_parents, frames,\n    "
       << (eq.checks.empty() ? "0, nullptr, nullptr, nullptr, nullptr, nullptr"
                             : std::to_string(eq.checks.size()) +
                                   ", check_kinds, check_descriptions, check_parameter_offsets, check_parameters, check_values")
       << ",\n    " << (has_residual ? "mass_times_acceleration" : "nullptr") << "};\n\n"
       << "}  // namespace\n}  // namespace " << name << "_equations\n\n"
       << "extern \"C\" const robomill_model_desc* robomill_model_" << name << "() {\n"
       << "  return &" << name << "_equations::description;\n}\n\n"
       << "#ifdef ROBOMILL_LOADABLE_MODEL\n"
       << "extern \"C\" const robomill_model_desc* robomill_model_entry() {\n"
       << "  return &" << name << "_equations::description;\n}\n#endif\n";
  GeneratedSource result;
  result.main = file.str();
  for (size_t u = 0; u < extra.size(); ++u)
    result.parts.push_back("// Part " + std::to_string(u + 2) + " of the equations of motion of the model '" + name +
                           "' (" + comment_text(source_label) + ", sha256 " + source_hash + "),\n// generated by robomill-gen " +
                           ROBOMILL_VERSION + ". Do not edit.\n#include <cmath>\n\nnamespace " + name + "_equations {\n" +
                           (extra[u].empty() ? "" : arguments) + extra[u] + "}  // namespace " + name + "_equations\n");
  return result;
}

std::string generate_cpp(const Equations& eq, const std::string& source_label, const std::string& source_hash,
                         CodeStatistics& stats) {
  return generate_sources(eq, source_label, source_hash, stats, 1).main;
}

}  // namespace robomill::gen
