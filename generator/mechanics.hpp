#pragma once
// From a model file to the equations of motion M(q,t) qdd = f(q, qd, t, u) by d'Alembert's
// principle (seed Eq. 1), built body by body on the expression graph, with their Jacobians,
// energies and the output frames' kinematics.
#include <array>
#include <string>
#include <vector>

#include "graph.hpp"
#include "model_file.hpp"

namespace robomill::gen {

struct OutputFrame {
  std::string name;
  std::array<GiNaC::ex, 3> position, velocity, angular_velocity;  // ground axes
  std::array<GiNaC::ex, 9> rotation;                              // column-major
  std::vector<GiNaC::ex> jacobian;                                // 6 x n, column-major
};

// Every frame's pose (the model's frames and the beams' node frames, parents before children), for
// a replay of the motion; no velocities or Jacobians.
struct FramePose {
  std::string name;
  int parent = -1;                        // index in Equations::frames, -1: ground
  std::array<GiNaC::ex, 3> position;      // ground axes
  std::array<GiNaC::ex, 9> rotation;      // column-major
  GiNaC::ex rest_length = 0;              // a beam node: the element's length, else 0
};

// A quantity of the parameters alone that the model's structure constrains (a body's mass, a
// beam's section, a parameter-only denominator), carried into the generated code so that the
// runtime checks the values a run will use (model defaults, case file, --set, --vary).
struct ParameterCheck {
  // the codes of robomill/model_abi.h (ROBOMILL_CHECK_...)
  enum Kind { positive = 1, inertia = 2, nonzero = 3, nonnegative = 4, direction = 5, gain = 6, sign = 7 } kind;
  std::string what;                // "body 'bob' mass (pendulum.toml:22)"
  int line = 0;                    // where the model file writes it
  std::vector<GiNaC::ex> values;   // one, six for an inertia (xx yy zz xy xz yz)
  std::vector<int> parameters;     // the indices of the parameters they depend on
};

struct Equations {
  ModelSpec spec;
  Graph graph;
  int n = 0;
  std::vector<GiNaC::symbol> q, qd, qdd, u, p;
  GiNaC::symbol t;
  std::vector<GiNaC::ex> mass_matrix;  // n x n, column-major
  std::vector<GiNaC::ex> forces;       // n
  std::vector<GiNaC::ex> mass_times_acceleration;  // n: M qdd by a pass of its own (no M); empty: none
  std::vector<GiNaC::ex> dforces_dq, dforces_dqd, dMqdd_dq, dforces_du;
  // Large models: the Jacobians come from tangent code, d f = df/dq dq + df/dqd dqd and
  // d(M qdd) = d(M qdd)/dq dq, evaluated column by column (exact, forward mode), instead of
  // n^2 symbolic derivatives that would make the generated file explode.
  bool tangent_jacobians = false;
  // Very large models: the Jacobians are central differences of the generated dynamics() (no
  // Jacobian code at all; see JacobianMethod).
  bool difference_jacobians = false;
  std::vector<GiNaC::symbol> dq, dqd;
  std::vector<GiNaC::ex> tangent_forces, tangent_Mqdd;
  GiNaC::ex kinetic_energy, potential_energy;
  std::vector<OutputFrame> outputs;
  std::vector<FramePose> frames;
  std::vector<ParameterCheck> checks;
};

// recursive: Newton–Euler and composite-body passes over the frame tree, each beam element a body
// of its root node's frame (code linear in the frames for f, coordinates x depth for M); used
// whenever each beam's coordinates move its own element's end node only, else body_partials.
// body_partials: d'Alembert body by body with every body's partial velocities for all
// coordinates (quadratic to cubic in the chain's length), kept as the reference.
enum class Formulation { recursive, body_partials };

// How the Jacobians of f and M qdd (the Newton matrix, the stiffness of `modes`) are generated.
// by_size: symbolic up to 8 coordinates (n^2 derivatives, cheapest to evaluate), tangent code up
// to 100 (exact, about three evaluations of M + f per column, and three times the code of M + f
// to compile), central differences of dynamics() above (two evaluations per column, relative
// error about 1e-9, and no Jacobian code: what makes 8 beam elements per link compile in
// minutes). Measured in README.md (Performance).
enum class JacobianMethod { by_size, symbolic, tangent, differences };
constexpr int tangent_jacobian_threshold = 8;       // above: tangent code
constexpr int difference_jacobian_threshold = 100;  // above: central differences
// "by-size", "symbolic", "tangent", "differences": robomill-gen's --jacobians values.
inline const char* jacobian_method_name(JacobianMethod m) {
  switch (m) {
    case JacobianMethod::symbolic: return "symbolic";
    case JacobianMethod::tangent: return "tangent";
    case JacobianMethod::differences: return "differences";
    default: return "by-size";
  }
}

// Checks the model's meaning (symbols, frames, masses, inertias, uses) and builds its equations.
// Throws robomill::UserError("FILE:LINE: ...").
void build_equations(const ModelSpec& spec, Equations& eq, Formulation formulation = Formulation::recursive,
                     JacobianMethod jacobians = JacobianMethod::by_size);

}  // namespace robomill::gen
