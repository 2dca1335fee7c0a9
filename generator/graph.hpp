#pragma once
// The expression graph: every non-trivial quantity (a rotation entry, a position, a partial
// velocity, a trig function) is an intermediate symbol with a small definition in terms of earlier
// ones. Derivatives are taken by the chain rule through these intermediates and memoized, so the
// cost grows with the size of the graph, never with the size of the expanded expressions.
// Identical definitions are merged when defined (value numbering): this is the common-subexpression
// elimination over all outputs together.
#include <ginac/ginac.h>

#include <functional>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

namespace robomill::gen {

// direction / direction_rate: the perturbation dq, dqd of a tangent (forward-mode) evaluation.
enum class VariableKind { coordinate, rate, acceleration, time, input, parameter, direction, direction_rate };

struct ExHash {
  size_t operator()(const GiNaC::ex& e) const { return e.gethash(); }
};

class Graph {
 public:
  struct Variable {
    GiNaC::symbol symbol;
    std::string name;  // as the user wrote it
    VariableKind kind;
    int index;         // within its kind
  };
  struct Node {
    GiNaC::symbol symbol;
    GiNaC::ex definition;
    std::string name;
    std::vector<uint64_t> depends;  // bit set over variables
    bool constant;                  // depends on parameters only
  };

  // All variables are added before the first definition.
  GiNaC::symbol add_variable(const std::string& name, VariableKind kind, int index);

  // A symbol standing for e (or e itself when it is a number, a symbol or a scaled symbol).
  GiNaC::ex define(const GiNaC::ex& e, const std::string& name_hint);
  // Total partial derivative with respect to variable x, through the intermediates.
  GiNaC::ex derivative(const GiNaC::ex& e, const GiNaC::symbol& x);
  // Time derivative along the motion: dq/dt = qd, dqd/dt = 0 (accelerations left out), dt/dt = 1.
  GiNaC::ex time_derivative(const GiNaC::ex& e);
  // Directional derivative d e = sum_k de/dq_k dq_k + de/dqd_k dqd_k (the direction variables must
  // exist): one tangent node per node, so the tangent code is about the size of the code it differentiates.
  GiNaC::ex directional_derivative(const GiNaC::ex& e);
  // The accelerations' part of the time derivative, sum_k de/dqd_k qdd_k: for a momentum (linear in
  // the rates) what the accelerations add to its rate of change, so M qdd without M.
  GiNaC::ex acceleration_part(const GiNaC::ex& e);
  bool depends_on(const GiNaC::ex& e, const GiNaC::symbol& x) const;
  // A cheaper form of a node's time derivative than the chain rule through its definition, built
  // when the derivative is first asked for (a rotated vector's: R' x' - rate e x R' x, not through
  // the derivatives of cos and sin). Ignored when e is not an intermediate or is already derived.
  void set_time_derivative_rule(const GiNaC::ex& node, std::function<GiNaC::ex()> rule);

  const std::vector<Node>& nodes() const { return nodes_; }
  const std::vector<Variable>& variables() const { return variables_; }
  int node_of(const GiNaC::ex& symbol) const;      // -1 if not an intermediate
  int variable_of(const GiNaC::ex& symbol) const;  // -1 if not a variable
  void symbols_in(const GiNaC::ex& e, std::vector<GiNaC::ex>& out) const;
  std::string name_of(const GiNaC::ex& symbol) const;
  // A text form independent of GiNaC's internal operand order (which follows hash values that
  // change from run to run): operands of sums and products sorted. Used wherever order matters
  // for the output, so that the same model file always gives the same bytes.
  std::string canonical(const GiNaC::ex& e) const;
  // The operands of e sorted by their canonical form.
  std::vector<GiNaC::ex> sorted_operands(const GiNaC::ex& e) const;
  // Whether a sum's first term, in run-independent order, has a negative coefficient.
  bool leads_negative(const GiNaC::ex& sum) const;
  std::string term_key(const GiNaC::ex& term) const;
  bool is_negative_term(const GiNaC::ex& term) const;
  GiNaC::ex sign_normal(const GiNaC::ex& e) const;

 private:
  std::vector<uint64_t> dependencies(const GiNaC::ex& e) const;
  std::string canonical_uncached(const GiNaC::ex& e) const;
  mutable std::unordered_map<GiNaC::ex, std::string, ExHash, GiNaC::ex_is_equal> canonical_cache_;
  GiNaC::ex hoist_functions(const GiNaC::ex& e, const std::string& hint);
  GiNaC::ex map_operands(const GiNaC::ex& e, const std::string& hint);
  GiNaC::ex node_derivative(int node, int variable);
  enum class Field { motion, direction, acceleration };
  const std::vector<GiNaC::ex>& seeds(Field field);
  GiNaC::ex along(const GiNaC::ex& e, Field field);
  GiNaC::ex node_along(int node, Field field);
  bool depends_on_rates(int node) const;
  std::string unique_name(const std::string& hint);

  std::vector<Variable> variables_;
  std::vector<Node> nodes_;
  std::map<GiNaC::ex, int, GiNaC::ex_is_less> node_index_, variable_index_;
  std::unordered_map<GiNaC::ex, int, ExHash, GiNaC::ex_is_equal> by_definition_;
  std::map<std::pair<int, int>, GiNaC::ex> derivative_memo_;
  std::map<int, GiNaC::ex> along_memo_[3];
  std::map<int, std::function<GiNaC::ex()>> motion_rules_;
  std::vector<GiNaC::ex> seeds_[3];
  std::map<std::string, int> name_use_;
  std::vector<uint64_t> parameter_mask_, rate_mask_;
};

// Expressions of a graph in double precision, for checks at generation (M positive definite): the
// nodes the targets need, evaluated in creation order (a node refers to earlier ones only).
class NumericEvaluator {
 public:
  NumericEvaluator(const Graph& graph, const std::vector<GiNaC::ex>& targets);
  // target_values[i] from the variables' values (indexed as Graph::variables()); false for an
  // expression it does not know (a function other than the elementary ones, a complex number).
  bool evaluate(const std::vector<double>& variable_values, std::vector<double>& target_values);

 private:
  bool value(const GiNaC::ex& e, const std::vector<double>& variable_values, double& out) const;
  const Graph& graph_;
  std::vector<GiNaC::ex> targets_;
  std::vector<int> needed_;  // node indices, ascending
  std::vector<double> node_values_;
};

// A name made of letters, digits and underscores from any text.
std::string sanitize(const std::string& text);

}  // namespace robomill::gen
