#include "milling/modal_tool.hpp"

#include <cstring>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace robomill::milling {
namespace {

// Constant block: c[0] = modes in x, c[1] = modes in y, then (mass, damping, stiffness) per mode,
// x modes first. The functions read the layout from the block itself.
int modes_x(const double* c) { return int(c[0]); }
int modes_total(const double* c) { return int(c[0]) + int(c[1]); }

extern "C" {
static void modal_constants(const double* p, double* c) {
  const int n = int(p[0]) + int(p[1]);
  std::memcpy(c, p, sizeof(double) * (2 + 3 * n));
}

static void modal_dynamics(const double* c, double, const double* q, const double* qd,
                           const double* u, double* M, double* f) {
  const int n = modes_total(c), nx = modes_x(c);
  for (int i = 0; i < n * n; ++i) M[i] = 0;
  for (int r = 0; r < n; ++r) {
    const double* mode = c + 2 + 3 * r;
    M[r * n + r] = mode[0];
    f[r] = (r < nx ? u[0] : u[1]) - mode[1] * qd[r] - mode[2] * q[r];
  }
}

static void modal_jacobians(const double* c, double, const double*, const double*, const double*,
                            const double*, double* dfdq, double* dfdqd, double* dMqdd_dq,
                            double* dfdu) {
  const int n = modes_total(c), nx = modes_x(c);
  for (int i = 0; i < n * n; ++i) dfdq[i] = dfdqd[i] = dMqdd_dq[i] = 0;
  for (int i = 0; i < n * 3; ++i) dfdu[i] = 0;
  for (int r = 0; r < n; ++r) {
    const double* mode = c + 2 + 3 * r;
    dfdq[r * n + r] = -mode[2];
    dfdqd[r * n + r] = -mode[1];
    dfdu[(r < nx ? 0 : 1) * n + r] = 1;  // column-major n x 3
  }
}

static void modal_energy(const double* c, double, const double* q, const double* qd, double* e) {
  const int n = modes_total(c);
  e[0] = e[1] = 0;
  for (int r = 0; r < n; ++r) {
    const double* mode = c + 2 + 3 * r;
    e[0] += 0.5 * mode[0] * qd[r] * qd[r];
    e[1] += 0.5 * mode[2] * q[r] * q[r];
  }
}

static void modal_outputs(const double* c, double, const double* q, const double* qd,
                          double* position, double* rotation, double* velocity,
                          double* angular_velocity, double* jacobian) {
  const int n = modes_total(c), nx = modes_x(c);
  for (int i = 0; i < 3; ++i) position[i] = velocity[i] = angular_velocity[i] = 0;
  for (int i = 0; i < 9; ++i) rotation[i] = (i % 4 == 0) ? 1 : 0;
  for (int i = 0; i < 6 * n; ++i) jacobian[i] = 0;
  for (int r = 0; r < n; ++r) {
    const int axis = r < nx ? 0 : 1;
    position[axis] += q[r];
    velocity[axis] += qd[r];
    jacobian[r * 6 + axis] = 1;
  }
}
}  // extern "C"

}  // namespace

Model make_modal_tool_model(const ModalDynamics& modes) {
  const int n = modes.size();
  if (n == 0) throw UserError("the modal tool needs at least one mode");
  std::vector<std::string> coordinate_names, parameter_names;
  std::vector<double> parameters = {double(modes.x.size()), double(modes.y.size())};
  parameter_names = {"modes_x", "modes_y"};
  for (int dir = 0; dir < 2; ++dir) {
    const auto& list = dir == 0 ? modes.x : modes.y;
    for (size_t i = 0; i < list.size(); ++i) {
      const Mode& m = list[i];
      if (!(m.mass > 0) || !(m.stiffness > 0) || m.damping < 0)
        throw UserError("mode " + std::string(dir == 0 ? "x" : "y") + std::to_string(i + 1) +
                        " needs a positive mass and stiffness and a damping >= 0");
      std::string base = std::string(dir == 0 ? "x" : "y") + std::to_string(i + 1);
      coordinate_names.push_back("q_" + base);
      for (const char* what : {"_mass", "_damping", "_stiffness"}) parameter_names.push_back(base + what);
      parameters.insert(parameters.end(), {m.mass, m.damping, m.stiffness});
    }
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
