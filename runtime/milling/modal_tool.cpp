#include "milling/modal_tool.hpp"

#include <cstring>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace robomill::milling {
namespace {

// Constant block: c[0] = modes in x, c[1] = modes in y, c[2] = directed modes, then (mass,
// damping, stiffness) per x and y mode and (mass, damping, stiffness, dx, dy, dz) per directed
// mode. The functions read the layout from the block itself.
int modes_total(const double* c) { return int(c[0]) + int(c[1]) + int(c[2]); }
int block_size(const double* c) { return 3 + 3 * (int(c[0]) + int(c[1])) + 6 * int(c[2]); }

// Mode r's (mass, damping, stiffness) and unit direction.
const double* mode_values(const double* c, int r, Eigen::Vector3d& direction) {
  const int nx = int(c[0]), nxy = nx + int(c[1]);
  if (r < nxy) {
    direction = r < nx ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    return c + 3 + 3 * r;
  }
  const double* v = c + 3 + 3 * nxy + 6 * (r - nxy);
  direction = Eigen::Vector3d(v[3], v[4], v[5]);
  return v;
}

extern "C" {
static void modal_constants(const double* p, double* c) { std::memcpy(c, p, sizeof(double) * block_size(p)); }

static void modal_dynamics(const double* c, double, const double* q, const double* qd,
                           const double* u, double* M, double* f) {
  const int n = modes_total(c);
  Eigen::Vector3d d;
  for (int i = 0; i < n * n; ++i) M[i] = 0;
  for (int r = 0; r < n; ++r) {
    const double* mode = mode_values(c, r, d);
    M[r * n + r] = mode[0];
    f[r] = d[0] * u[0] + d[1] * u[1] + d[2] * u[2] - mode[1] * qd[r] - mode[2] * q[r];
  }
}

static void modal_jacobians(const double* c, double, const double*, const double*, const double*,
                            const double*, double* dfdq, double* dfdqd, double* dMqdd_dq,
                            double* dfdu) {
  const int n = modes_total(c);
  Eigen::Vector3d d;
  for (int i = 0; i < n * n; ++i) dfdq[i] = dfdqd[i] = dMqdd_dq[i] = 0;
  for (int r = 0; r < n; ++r) {
    const double* mode = mode_values(c, r, d);
    dfdq[r * n + r] = -mode[2];
    dfdqd[r * n + r] = -mode[1];
    for (int k = 0; k < 3; ++k) dfdu[k * n + r] = d[k];  // column-major n x 3
  }
}

static void modal_energy(const double* c, double, const double* q, const double* qd, double* e) {
  const int n = modes_total(c);
  Eigen::Vector3d d;
  e[0] = e[1] = 0;
  for (int r = 0; r < n; ++r) {
    const double* mode = mode_values(c, r, d);
    e[0] += 0.5 * mode[0] * qd[r] * qd[r];
    e[1] += 0.5 * mode[2] * q[r] * q[r];
  }
}

static void modal_outputs(const double* c, double, const double* q, const double* qd,
                          double* position, double* rotation, double* velocity,
                          double* angular_velocity, double* jacobian) {
  const int n = modes_total(c);
  Eigen::Vector3d d;
  for (int i = 0; i < 3; ++i) position[i] = velocity[i] = angular_velocity[i] = 0;
  for (int i = 0; i < 9; ++i) rotation[i] = (i % 4 == 0) ? 1 : 0;
  for (int i = 0; i < 6 * n; ++i) jacobian[i] = 0;
  for (int r = 0; r < n; ++r) {
    mode_values(c, r, d);
    for (int k = 0; k < 3; ++k) {
      position[k] += d[k] * q[r];
      velocity[k] += d[k] * qd[r];
      jacobian[r * 6 + k] = d[k];
    }
  }
}
}  // extern "C"

void check_mode(const Mode& m, const std::string& name) {
  if (!(m.mass > 0) || !(m.stiffness > 0) || !(m.damping >= 0))
    throw UserError("mode " + name + " needs a positive mass and stiffness and a damping >= 0");
}

}  // namespace

Model make_modal_tool_model(const ModalDynamics& modes) {
  const int n = modes.size();
  if (n == 0) throw UserError("the modal tool needs at least one mode");
  std::vector<std::string> coordinate_names, parameter_names;
  std::vector<double> parameters = {double(modes.x.size()), double(modes.y.size()), double(modes.directed.size())};
  parameter_names = {"modes_x", "modes_y", "modes_directed"};
  for (int dir = 0; dir < 2; ++dir) {
    const auto& list = dir == 0 ? modes.x : modes.y;
    for (size_t i = 0; i < list.size(); ++i) {
      const Mode& m = list[i];
      std::string base = std::string(dir == 0 ? "x" : "y") + std::to_string(i + 1);
      check_mode(m, base);
      coordinate_names.push_back("q_" + base);
      for (const char* what : {"_mass", "_damping", "_stiffness"}) parameter_names.push_back(base + what);
      parameters.insert(parameters.end(), {m.mass, m.damping, m.stiffness});
    }
  }
  for (size_t i = 0; i < modes.directed.size(); ++i) {
    const DirectedMode& m = modes.directed[i];
    const std::string base = "m" + std::to_string(i + 1);
    check_mode(m.mode, base);
    if (!(std::abs(m.direction.norm() - 1) < 1e-9))
      throw UserError("mode " + base + " needs a unit direction");
    coordinate_names.push_back("q_" + base);
    for (const char* what : {"_mass", "_damping", "_stiffness", "_dx", "_dy", "_dz"}) parameter_names.push_back(base + what);
    parameters.insert(parameters.end(), {m.mode.mass, m.mode.damping, m.mode.stiffness, m.direction.x(),
                                         m.direction.y(), m.direction.z()});
  }
  std::vector<const char*> cn, pn;
  for (const auto& s : coordinate_names) cn.push_back(s.c_str());
  for (const auto& s : parameter_names) pn.push_back(s.c_str());
  static const char* const inputs[] = {"Fx", "Fy", "Fz"};
  static const char* const outputs[] = {"tcp"};
  std::vector<double> zeros(n, 0.0);
  robomill_model_desc desc{};
  desc.abi_version = ROBOMILL_ABI_VERSION;
  desc.name = "modal_tool";
  desc.source_hash = "";
  desc.generator_version = "runtime";
  desc.n_coordinates = n;
  desc.n_inputs = 3;
  desc.n_parameters = int(parameters.size());
  desc.n_constants = int(parameters.size());
  desc.n_outputs = 1;
  desc.coordinate_names = cn.data();
  desc.initial_q = zeros.data();
  desc.initial_qd = zeros.data();
  desc.input_names = inputs;
  desc.parameter_names = pn.data();
  desc.parameter_defaults = parameters.data();
  desc.output_names = outputs;
  desc.constants = modal_constants;
  desc.dynamics = modal_dynamics;
  desc.jacobians = modal_jacobians;
  desc.energy = modal_energy;
  desc.outputs = modal_outputs;
  return make_model(desc);  // copies the names and values
}

}  // namespace robomill::milling
