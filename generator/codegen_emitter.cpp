// The emitter of codegen_emitter.hpp: the text escapes and number format of the generated code,
// the expression printer (trig hoisted, small integer powers unrolled, operations counted) and the
// function writer (aliases, nodes in graph order, stores; parts and a workspace for long functions).
#include "codegen_emitter.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace robomill::gen::detail {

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
      "primal_ready", "store_arrays", "sin_of", "cos_of", "sin_cos_quadrant"};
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

// Taylor coefficients 1/k! with the signs of sin and cos (exactly what the series is; the
// truncation after r^17 and r^16 is below 1e-19 for |r| <= pi/4).
const char* const trig_functions_text =
    "// sin and cos without a call into libm, whose sincos costs as much as the arithmetic of M and f\n"
    "// on a 7-joint arm: x = k pi/2 + r, |r| <= pi/4 (pi/2 in three parts of at most 33 bits, so that k\n"
    "// times each is exact for |k| < 2^19), then the Taylor series of sin r to r^17 and of cos r to r^16\n"
    "// (truncation below 1e-19), the quadrant's choice and sign by table (no branch). Once inlined,\n"
    "// sin_of(x) and cos_of(x) of one angle share one reduction and one pair of series. libm's beyond\n"
    "// |x| = 8e5 (and for NaN).\n"
    "inline double sin_cos_quadrant(double x, long shift) {\n"
    "  const double k = (x * 0.63661977236758138 + 6755399441055744.0) - 6755399441055744.0;  // nearest integer\n"
    "  const double r = ((x - k * 1.5707963267341256) - k * 6.077100506303966e-11) - k * 2.0222662487959506e-21;\n"
    "  const double r2 = r * r;\n"
    "  const double s = r + r * r2 * (-0.16666666666666666 + r2 * (0.0083333333333333332 + r2 * (-0.00019841269841269841 +\n"
    "                   r2 * (2.7557319223985893e-06 + r2 * (-2.505210838544172e-08 + r2 * (1.6059043836821613e-10 +\n"
    "                   r2 * (-7.6471637318198164e-13 + r2 * 2.8114572543455206e-15)))))));\n"
    "  const double c = 1.0 + r2 * (-0.5 + r2 * (0.041666666666666664 + r2 * (-0.0013888888888888889 +\n"
    "                   r2 * (2.4801587301587302e-05 + r2 * (-2.7557319223985888e-07 + r2 * (2.08767569878681e-09 +\n"
    "                   r2 * (-1.1470745597729725e-11 + r2 * 4.7794773323873853e-14)))))));\n"
    "  const long n = static_cast<long>(k) + shift;  // cos x = sin(x + pi/2)\n"
    "  const double value[2] = {s, c}, sign[2] = {1.0, -1.0};\n"
    "  return value[n & 1] * sign[(n & 2) >> 1];\n"
    "}\n"
    "inline double sin_of(double x) { return std::fabs(x) < 8e5 ? sin_cos_quadrant(x, 0) : std::sin(x); }\n"
    "inline double cos_of(double x) { return std::fabs(x) < 8e5 ? sin_cos_quadrant(x, 1) : std::cos(x); }\n";

std::string Printer::name(const ex& s) const {
  std::string n = sanitize(g_.name_of(s));
  return reserved_names().count(n) ? n + "_" : n;
}

// Precedence: 0 sum, 1 product, 2 atom.
std::string Printer::print(const ex& e, int context) {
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

std::string Printer::print_mul(const ex& e, int context) {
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

std::string Printer::print_power(const ex& e, int context) {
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

std::string Printer::print_function(const ex& e) {
  const std::string fname = ex_to<GiNaC::function>(e).get_name();
  static const std::set<std::string> direct = {"sin", "cos", "tan", "exp", "log", "asin",
                                               "acos", "atan", "sinh", "cosh", "tanh", "abs",
                                               "atan2"};
  if (!direct.count(fname)) throw std::runtime_error("function " + fname + " has no C++ form here");
  ++ops_.calls;
  // sin and cos by the generated file's own inline functions (trig_functions_text)
  std::string s = (fname == "sin" || fname == "cos" ? fname + "_of" : "std::" + fname) + "(";
  for (size_t i = 0; i < e.nops(); ++i) s += (i ? ", " : "") + print(e.op(i));
  return s + ")";
}

// split_primal (tangent code): the nodes that do not depend on the direction (dq, dqd) go first,
// in parts of their own that the function skips when called with primal_ready = true: their
// values are still in its workspace from the call before (same q, qd, qdd, u, t; same thread).
//
// `optional`: arrays (pointer arguments of the function) whose targets are computed and stored
// only when every one of them is non-null, and with split_primal only by a call that computes the
// primal nodes; the nodes only they need are computed under the same condition. For M and f in
// the tangent code: one kinematics pass gives them and the Jacobians' primal nodes together.
WrittenFunction FunctionWriter::write(const std::string& signature, const std::vector<Target>& targets,
                                      const std::vector<std::pair<std::string, int>>& zero_fill, OperationCount& ops,
                                      long& temporaries, bool split_primal, const std::vector<std::string>& optional) {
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
  if (order.size() + optional_order.size() > whole_function_temporaries)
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

std::string FunctionWriter::kind_array(VariableKind kind) {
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
bool FunctionWriter::write_variable_aliases(std::ostringstream& out, const Printer& printer, const std::set<int>& variables,
                                            const std::string& prefix, const std::string& indent) const {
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

void FunctionWriter::write_targets(std::ostringstream& out, Printer& printer, const std::vector<Target>& targets,
                                   const std::vector<std::pair<std::string, int>>& zero_fill,
                                   const std::string& indent) const {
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

bool FunctionWriter::is_optional(const std::string& array, const std::vector<std::string>& optional) {
  return std::find(optional.begin(), optional.end(), array) != optional.end();
}

// (required, optional) zero fills
std::pair<FunctionWriter::ZeroFill, FunctionWriter::ZeroFill> FunctionWriter::split_fill(const ZeroFill& zero_fill, const std::vector<std::string>& optional) {
  std::pair<ZeroFill, ZeroFill> split;
  for (const auto& z : zero_fill) (is_optional(z.first, optional) ? split.second : split.first).push_back(z);
  return split;
}

// The condition under which the optional targets are computed and stored.
std::string FunctionWriter::optional_guard(const std::vector<std::string>& optional, bool split_primal) {
  std::string s = split_primal ? "!primal_ready" : "";
  for (const auto& a : optional) s += (s.empty() ? "" : " && ") + a + " != nullptr";
  return s;
}

// Symbols an expression reads: variables, constant nodes, and the other nodes.
void FunctionWriter::reads(const ex& e, std::set<int>& variables, std::set<int>& constants, std::set<int>& nodes) const {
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
void FunctionWriter::write_reads(std::ostringstream& out, const Printer& printer, const std::set<int>& variables,
                                 const std::set<int>& constants, const std::set<int>& nodes, const std::vector<int>& slot,
                                 const std::string& constants_array, const std::string& indent) const {
  write_variable_aliases(out, printer, variables, "a.", indent);
  for (int n : constants)
    out << indent << "const double " << printer.name(g_.nodes()[n].symbol) << " = " << constants_array << "[" << slot_[n] << "];\n";
  for (int n : nodes) out << indent << "const double " << printer.name(g_.nodes()[n].symbol) << " = w[" << slot[n] << "];\n";
}

WrittenFunction FunctionWriter::write_in_parts(const std::string& signature, const std::vector<Target>& targets,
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

std::string FunctionWriter::argument_or_null(const std::string& signature, const std::string& arg) {
  const bool present = signature.find("* " + arg + ",") != std::string::npos ||
                       signature.find("* " + arg + ")") != std::string::npos;
  return present ? arg : "nullptr";
}

}  // namespace robomill::gen::detail
