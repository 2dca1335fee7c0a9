#include "codegen.hpp"

#include "codegen_emitter.hpp"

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

using detail::comment_text;
using detail::FunctionWriter;
using detail::number;
using detail::part_temporaries;
using detail::Printer;
using detail::string_literal_text;
using detail::Target;
using detail::trig_functions_text;
using detail::WrittenFunction;

namespace {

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

// qdd = M^-1 f as straight-line code: M and f from dynamics(), then M = L D L^T (L unit
// triangular, D diagonal; no pivoting, M being symmetric positive definite) and the two triangular
// solves, with a named temporary per entry, named by coordinate indices. The coordinates are
// eliminated last first (a model file lists a frame's coordinates after its parent's), so that on a
// tree L keeps M's zeros (Featherstone's L^T D L); what is zero at every state is skipped. Reads the
// lower triangle of M (column-major, i >= j: M[i + n j]).
std::string forward_dynamics_text(const std::vector<ex>& mass, int n, OperationCount& ops, long& temporaries) {
  std::vector<int> order(static_cast<size_t>(n));  // order[0] is eliminated first
  for (int k = 0; k < n; ++k) order[size_t(k)] = n - 1 - k;
  // nonzero[i][j]: entry (i, j) of L (i eliminated after j), of D for i == j, may be nonzero
  std::vector<std::vector<char>> nonzero(size_t(n), std::vector<char>(size_t(n), 0));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) nonzero[i][j] = !mass[size_t(i + n * j)].is_zero();
  auto id = [](int i, int j) { return std::to_string(i) + "_" + std::to_string(j); };
  std::ostringstream out;
  out << "  double M[" << n * n << "], f[" << n << "];\n"
      << "  dynamics(c, t, q, qd, u, M, f);\n"
      << "  // M = L D L^T, coordinate " << order[0] << " first: LD_i_j = L_ij D_j, L_i_j, D_j and Dinv_j = 1 / D_j\n";
  for (int jj = 0; jj < n; ++jj) {
    const int j = order[size_t(jj)];
    for (int ii = jj; ii < n; ++ii) {
      const int i = order[size_t(ii)];
      // a_ij = M_ij - sum over the k eliminated before j of L_ik D_k L_jk
      std::string sum = nonzero[i][j] ? "M[" + std::to_string(std::max(i, j) + n * std::min(i, j)) + "]" : "";
      for (int kk = 0; kk < jj; ++kk) {
        const int k = order[size_t(kk)];
        if (!nonzero[i][k] || !nonzero[j][k]) continue;
        if (!sum.empty()) ++ops.additions;
        sum += (sum.empty() ? "-" : " - ") + ("LD_" + id(i, k)) + " * L_" + id(j, k);
        ++ops.multiplications;
      }
      if (i == j) {
        if (sum.empty()) throw std::logic_error("a zero diagonal entry of M");
        out << "  const double D_" << j << " = " << sum << ";\n"
            << "  const double Dinv_" << j << " = 1.0 / D_" << j << ";\n";
        ++ops.divisions;
        temporaries += 2;
        continue;
      }
      nonzero[i][j] = !sum.empty();
      if (sum.empty()) continue;
      out << "  const double LD_" << id(i, j) << " = " << sum << ";\n"
          << "  const double L_" << id(i, j) << " = LD_" << id(i, j) << " * Dinv_" << j << ";\n";
      ++ops.multiplications;
      temporaries += 2;
    }
  }
  out << "  // L y = f, then L^T qdd = D^-1 y\n";
  for (int ii = 0; ii < n; ++ii) {
    const int i = order[size_t(ii)];
    std::string sum = "f[" + std::to_string(i) + "]";
    for (int kk = 0; kk < ii; ++kk) {
      const int k = order[size_t(kk)];
      if (!nonzero[i][k]) continue;
      sum += " - L_" + id(i, k) + " * y_" + std::to_string(k);
      ++ops.multiplications;
      ++ops.additions;
    }
    out << "  const double y_" << i << " = " << sum << ";\n";
    ++temporaries;
  }
  for (int ii = n - 1; ii >= 0; --ii) {
    const int i = order[size_t(ii)];
    std::string sum = "y_" + std::to_string(i) + " * Dinv_" + std::to_string(i);
    ++ops.multiplications;
    for (int kk = ii + 1; kk < n; ++kk) {
      const int k = order[size_t(kk)];
      if (!nonzero[k][i]) continue;
      sum += " - L_" + id(k, i) + " * x_" + std::to_string(k);
      ++ops.multiplications;
      ++ops.additions;
    }
    out << "  const double x_" << i << " = " << sum << ";\n";
    ++temporaries;
  }
  for (int i = 0; i < n; ++i) out << "  qdd[" << i << "] = x_" << i << ";\n";
  return out.str();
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

  // qdd for explicit uses (an explicit step, a benchmark) without a general factorization.
  std::string forward;
  if (n > 0 && n <= forward_dynamics_max_coordinates) {
    OperationCount solve;
    const std::string text = forward_dynamics_text(eq.mass_matrix, n, solve, temporaries);
    stats.forward = stats.dynamics;
    stats.forward.additions += solve.additions;
    stats.forward.multiplications += solve.multiplications;
    stats.forward.divisions += solve.divisions;
    char count[160];
    std::snprintf(count, sizeof count, "%ld operations after dynamics() (%ld +, %ld *, %ld /)", solve.total(),
                  solve.additions, solve.multiplications, solve.divisions);
    forward = "// qdd = M^-1 f: M and f as dynamics() gives them, then M = L D L^T and two triangular solves in\n"
              "// straight-line code (no pivoting: M is symmetric positive definite; the last coordinate eliminated\n"
              "// first, so that a tree's zeros stay zero in L), the entries that are zero at every state skipped;\n"
              "// " + std::string(count) + ".\n"
              "void forward_dynamics(const double* c, double t, const double* q, const double* qd, const double* u, "
              "double* qdd) {\n" + text + "}\n";
  }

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
       << (forward.empty() ? std::string() : line("forward dynamics (qdd)", stats.forward))
       << (has_residual ? line("M qdd and f (no M)", stats.residual) : std::string())
       << line("jacobians", stats.jacobians)
       << line("energy", stats.energy) << line("outputs", stats.outputs) << line("frames (replay)", stats.frames)
       << line("constants (once)", stats.constants) << "// named temporaries: " << temporaries
       << "; constant block: " << n_constants << " values\n\n"
       << (parts.empty() ? "" : "// Functions of more than " + std::to_string(detail::whole_function_temporaries) +
                                    " temporaries are cut into parts (about " + std::to_string(part_temporaries) +
                                    " each, so that GCC\n// compiles them at -O2 in seconds)" +
                                    (extra.empty() ? "" : ", spread over this file and " + std::to_string(extra.size()) +
                                                              " more translation units (" + name + "_2.cpp, ...)") +
                                    ".\n")
       << "#include <cmath>\n" << (parts.empty() && !eq.difference_jacobians ? "" : "#include <vector>\n") << "\n#include \"robomill/model_abi.h\"\n\n"
       << "namespace " << name << "_equations {\n" << trig_functions_text << "\n" << (parts.empty() ? "" : arguments + declarations + local_parts)
       << "namespace {\n\n"
       << body.str() << dynamics << "\n" << (forward.empty() ? "" : forward + "\n") << (residual.empty() ? "" : residual + "\n") << (fused.empty() ? "" : fused + "\n") << jacobians << "\n" << energy << "\n" << outputs << "\n" << frames << "\n"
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
       << ",\n    " << (has_residual ? "mass_times_acceleration" : "nullptr") << ", "
       << (forward.empty() ? "nullptr" : "forward_dynamics") << "};\n\n"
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
                           trig_functions_text + "\n" +
                           (extra[u].empty() ? "" : arguments) + extra[u] + "}  // namespace " + name + "_equations\n");
  return result;
}

std::string generate_cpp(const Equations& eq, const std::string& source_label, const std::string& source_hash,
                         CodeStatistics& stats) {
  return generate_sources(eq, source_label, source_hash, stats, 1).main;
}

}  // namespace robomill::gen
