#include "core/model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "core/parameter_checks.hpp"

namespace robomill {
namespace {
int find(const std::vector<std::string>& names, const std::string& name) {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}
std::vector<std::string> copy_names(const char* const* names, int n) {
  std::vector<std::string> out;
  for (int i = 0; i < n; ++i) out.emplace_back(names[i]);
  return out;
}
}  // namespace

int Model::coordinate_index(const std::string& n) const { return find(coordinate_names, n); }
int Model::input_index(const std::string& n) const { return find(input_names, n); }
int Model::parameter_index(const std::string& n) const { return find(parameter_names, n); }
int Model::output_index(const std::string& n) const { return find(output_names, n); }
int Model::frame_index(const std::string& n) const { return find(frame_names, n); }

Model make_model(const robomill_model_desc& desc, std::shared_ptr<void> library) {
  // The version comes first in every version of the table, so it can be read before the rest.
  if (desc.abi_version != ROBOMILL_ABI_VERSION)
    throw UserError(std::string("model ") + (desc.abi_version >= 1 && desc.abi_version <= ROBOMILL_ABI_VERSION ? desc.name : "?") +
                    " was built for model interface version " + std::to_string(desc.abi_version) +
                    ", this robomill has " + std::to_string(ROBOMILL_ABI_VERSION) +
                    ": regenerate and recompile it (robomill compile MODEL.toml)");
  Model m;
  m.name = desc.name;
  m.source_hash = desc.source_hash ? desc.source_hash : "";
  m.generator_version = desc.generator_version ? desc.generator_version : "";
  m.nq = desc.n_coordinates;
  m.nu = desc.n_inputs;
  m.nout = desc.n_outputs;
  m.coordinate_names = copy_names(desc.coordinate_names, m.nq);
  m.input_names = copy_names(desc.input_names, m.nu);
  m.parameter_names = copy_names(desc.parameter_names, desc.n_parameters);
  m.output_names = copy_names(desc.output_names, m.nout);
  if (desc.frames && desc.n_frames > 0) {
    m.nframes = desc.n_frames;
    m.frame_names = copy_names(desc.frame_names, m.nframes);
    m.frame_parents.assign(desc.frame_parents, desc.frame_parents + m.nframes);
    for (const auto& o : m.output_names) m.output_frames.push_back(m.frame_index(o));
    if (std::find(m.output_frames.begin(), m.output_frames.end(), -1) != m.output_frames.end()) m.output_frames.clear();
  }
  m.initial_q = Eigen::Map<const Eigen::VectorXd>(desc.initial_q, m.nq);
  m.initial_qd = Eigen::Map<const Eigen::VectorXd>(desc.initial_qd, m.nq);
  m.parameter_values.assign(desc.parameter_defaults, desc.parameter_defaults + desc.n_parameters);
  m.parameter_sources.assign(desc.n_parameters, "");
  m.constants.assign(desc.n_constants, 0.0);
  m.functions = desc;
  m.functions.name = nullptr;
  m.library = std::move(library);
  m.functions.constants(m.parameter_values.data(), m.constants.data());
  return m;
}

void set_parameter(Model& model, const std::string& name, double value, const std::string& source) {
  int i = model.parameter_index(name);
  if (i < 0) throw UserError("model " + model.name + " has no parameter '" + name + "'");
  model.parameter_values[i] = value;
  model.parameter_sources[i] = source;
  model.functions.constants(model.parameter_values.data(), model.constants.data());
}

namespace {
std::string value_text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}
// "case.toml:12: parameter m1 = -1" for the parameters of `indices` that were set, else the defaults.
std::string set_where(const Model& m, const std::vector<int>& indices) {
  std::string where, rest;
  for (int i : indices) {
    const std::string& source = m.parameter_sources[i];
    const std::string text = "parameter " + m.parameter_names[i] + " = " + value_text(m.parameter_values[i]);
    if (where.empty() && !source.empty())
      where = source + ": " + text;
    else
      rest += (rest.empty() ? "" : ", ") + text + (source.empty() ? " (model default)" : " (" + source + ")");
  }
  if (where.empty()) return "model " + m.name + ": with its default " + rest;
  return rest.empty() ? where : where + " (with " + rest + ")";
}
}  // namespace

void check_parameter_values(const Model& m) {
  const int np = static_cast<int>(m.parameter_values.size());
  for (int i = 0; i < np; ++i)
    if (!std::isfinite(m.parameter_values[i]))
      throw UserError(set_where(m, {i}) + ": a parameter must be a finite number");
    else if (std::abs(m.parameter_values[i]) > max_parameter_magnitude)
      throw UserError(set_where(m, {i}) + ": a parameter " + check_magnitude(ROBOMILL_CHECK_POSITIVE, &m.parameter_values[i]));
  const robomill_model_desc& d = m.functions;
  if (d.n_checks > 0 && d.check_values) {
    int nv = 0;
    for (int k = 0; k < d.n_checks; ++k) nv += check_value_count(d.check_kinds[k]);
    std::vector<double> values(nv), defaults(nv);
    d.check_values(m.parameter_values.data(), values.data());
    d.check_values(d.parameter_defaults, defaults.data());
    for (int k = 0, at = 0; k < d.n_checks; at += check_value_count(d.check_kinds[k]), ++k) {
      const int kind = d.check_kinds[k];
      const std::string too_large = check_magnitude(kind, &values[at]);  // an error for every kind
      const std::string wrong = too_large.empty() ? check_violation(kind, &values[at], &defaults[at]) : too_large;
      if (wrong.empty()) continue;
      const std::vector<int> uses(d.check_parameters + d.check_parameter_offsets[k],
                                  d.check_parameters + d.check_parameter_offsets[k + 1]);
      const std::string text = set_where(m, uses) + " makes " + d.check_descriptions[k] + " = " +
                               check_values_text(kind, &values[at]) + ", which " + wrong;
      if (too_large.empty() && check_is_warning(kind))
        std::fprintf(stderr, "warning: %s\n", text.c_str());
      else
        throw UserError(text);
    }
  }
  // what no check names (an overflow in a product of parameters) still may not reach a run
  for (double c : m.constants)
    if (!std::isfinite(c)) {
      std::vector<int> all;
      for (int i = 0; i < np; ++i)
        if (!m.parameter_sources[i].empty()) all.push_back(i);
      throw UserError(set_where(m, all) + ": the parameter values make a constant of model " + m.name +
                      " infinite or not a number (a value too large?)");
    }
  // bodies of mass 0 (rotors) and semidefinite inertias are legal where M stays positive
  // definite: checked at the initial state with the values of the run (the generator samples more
  // states at the defaults)
  if (m.nq > 0 && m.functions.dynamics) {
    std::vector<double> M(size_t(m.nq) * m.nq), f(m.nq), u(std::max(m.nu, 1), 0.0);
    m.functions.dynamics(m.constants.data(), 0.0, m.initial_q.data(), m.initial_qd.data(), u.data(), M.data(), f.data());
    bool zero = false;
    const int j = singular_coordinate(M.data(), m.nq, zero);
    if (j >= 0) {
      std::vector<int> set;
      for (int i = 0; i < np; ++i)
        if (!m.parameter_sources[i].empty()) set.push_back(i);
      throw UserError((set.empty() ? "model " + m.name + ": its default parameters make" : set_where(m, set) + " makes") + " the mass matrix of model " + m.name +
                      " singular at the initial state, which must be positive definite: coordinate '" + m.coordinate_names[j] +
                      (zero ? "' moves no mass or inertia" : "' moves no inertia that the coordinates before it do not"));
    }
  }
}

Data::Data(const Model& m)
    : mass_matrix(m.nq, m.nq),
      forces(m.nq),
      mass_times_acceleration(m.nq),
      acceleration(m.nq),
      mass_factorization(m.nq),
      dforces_dq(m.nq, m.nq),
      dforces_dqd(m.nq, m.nq),
      dMqdd_dq(m.nq, m.nq),
      dforces_du(m.nq, m.nu),
      output_position(3, m.nout),
      output_rotation(3, 3 * m.nout),
      output_velocity(3, m.nout),
      output_angular_velocity(3, m.nout),
      output_jacobian(6, m.nq * m.nout),
      frame_position(3, m.nframes),
      frame_rotation(3, 3 * m.nframes),
      frame_rest_length(m.nframes) {}

void compute_dynamics(const Model& m, Data& d, double t, const Eigen::VectorXd& q,
                      const Eigen::VectorXd& qd, const Eigen::VectorXd& u) {
  m.functions.dynamics(m.constants.data(), t, q.data(), qd.data(), u.data(), d.mass_matrix.data(),
                       d.forces.data());
}

bool compute_mass_times_acceleration(const Model& m, Data& d, double t, const Eigen::VectorXd& q,
                                     const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                                     const Eigen::VectorXd& u) {
  if (!m.functions.mass_times_acceleration) {
    compute_dynamics(m, d, t, q, qd, u);
    d.mass_times_acceleration.noalias() = d.mass_matrix * qdd;
    return true;
  }
  m.functions.mass_times_acceleration(m.constants.data(), t, q.data(), qd.data(), qdd.data(), u.data(),
                                      d.mass_times_acceleration.data(), d.forces.data());
  return false;
}

bool compute_forward_dynamics(const Model& m, Data& d, double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                              const Eigen::VectorXd& u) {
  if (!m.functions.forward_dynamics) {
    compute_dynamics(m, d, t, q, qd, u);
    d.mass_factorization.compute(d.mass_matrix);
    d.acceleration = d.forces;
    d.mass_factorization.solveInPlace(d.acceleration);
    return true;
  }
  m.functions.forward_dynamics(m.constants.data(), t, q.data(), qd.data(), u.data(), d.acceleration.data());
  return false;
}

void compute_jacobians(const Model& m, Data& d, double t, const Eigen::VectorXd& q,
                       const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                       const Eigen::VectorXd& u) {
  m.functions.jacobians(m.constants.data(), t, q.data(), qd.data(), qdd.data(), u.data(),
                        d.dforces_dq.data(), d.dforces_dqd.data(), d.dMqdd_dq.data(),
                        d.dforces_du.data());
}

void compute_dynamics_and_jacobians(const Model& m, Data& d, double t, const Eigen::VectorXd& q,
                                    const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                                    const Eigen::VectorXd& u) {
  if (!m.functions.dynamics_and_jacobians) {
    compute_dynamics(m, d, t, q, qd, u);
    compute_jacobians(m, d, t, q, qd, qdd, u);
    return;
  }
  m.functions.dynamics_and_jacobians(m.constants.data(), t, q.data(), qd.data(), qdd.data(), u.data(),
                                     d.mass_matrix.data(), d.forces.data(), d.dforces_dq.data(),
                                     d.dforces_dqd.data(), d.dMqdd_dq.data(), d.dforces_du.data());
}

void compute_energy(const Model& m, Data& d, double t, const Eigen::VectorXd& q,
                    const Eigen::VectorXd& qd) {
  double e[2];
  m.functions.energy(m.constants.data(), t, q.data(), qd.data(), e);
  d.kinetic_energy = e[0];
  d.potential_energy = e[1];
}

void compute_outputs(const Model& m, Data& d, double t, const Eigen::VectorXd& q,
                     const Eigen::VectorXd& qd) {
  m.functions.outputs(m.constants.data(), t, q.data(), qd.data(), d.output_position.data(),
                      d.output_rotation.data(), d.output_velocity.data(),
                      d.output_angular_velocity.data(), d.output_jacobian.data());
}

void compute_frames(const Model& m, Data& d, double t, const Eigen::VectorXd& q) {
  m.functions.frames(m.constants.data(), t, q.data(), d.frame_position.data(), d.frame_rotation.data(),
                     d.frame_rest_length.data());
}

void compute_output_poses(const Model& m, Data& d, double t, const Eigen::VectorXd& q,
                          const Eigen::VectorXd& qd) {
  if (m.output_frames.empty()) return compute_outputs(m, d, t, q, qd);
  compute_frames(m, d, t, q);
  for (int k = 0; k < m.nout; ++k) {
    const int f = m.output_frames[size_t(k)];
    d.output_position.col(k) = d.frame_position.col(f);
    d.output_rotation.block<3, 3>(0, 3 * k) = d.frame_rotation.block<3, 3>(0, 3 * f);
  }
}

}  // namespace robomill
