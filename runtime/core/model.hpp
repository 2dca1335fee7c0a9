#pragma once
// Pinocchio-style split: `Model` is the constant description of a mechanical system (sizes, names,
// parameter values and the functions that evaluate it); `Data` is the workspace one simulation
// writes into. Algorithms are free functions `algo(model, data, ...)`; none allocates.
#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

#include "robomill/model_abi.h"

namespace robomill {

struct Model {
  std::string name;
  std::string source_hash;
  std::string generator_version;
  int nq = 0;    // configuration parameters
  int nu = 0;    // inputs
  int nout = 0;  // output frames
  int nframes = 0;  // every frame (0: the model does not describe them)
  std::vector<std::string> coordinate_names, input_names, parameter_names, output_names, frame_names;
  std::vector<int> frame_parents;  // index of each frame's parent, -1: ground
  std::vector<int> output_frames;  // each output's index among the frames; empty: not all are frames
  Eigen::VectorXd initial_q, initial_qd;
  std::vector<double> parameter_values;
  // where each value was written ("" for the model's default): "case.toml:12", "--set m=2"
  std::vector<std::string> parameter_sources;
  std::vector<double> constants;  // derived from parameter_values by `functions.constants`
  robomill_model_desc functions{};  // the function table (names/pointers inside are not used)
  std::shared_ptr<void> library;    // keeps a dlopen'ed model alive while any copy exists

  int coordinate_index(const std::string& name) const;  // -1 if absent
  int input_index(const std::string& name) const;
  int parameter_index(const std::string& name) const;
  int output_index(const std::string& name) const;
  int frame_index(const std::string& name) const;
};

// Builds a Model from a function table (copies the names; constants from the default parameters).
Model make_model(const robomill_model_desc& desc, std::shared_ptr<void> library = nullptr);

// Changes one parameter and recomputes the constants. Throws UserError for an unknown name.
// `source` says where the value was written, for the messages of check_parameter_values.
void set_parameter(Model& model, const std::string& name, double value, const std::string& source = "");

// Checks the parameter values a run will use, once they are final: every value finite, every
// quantity the model's structure constrains (its parameter checks: masses, inertias, beam
// sections, denominators) in range, every constant finite. Throws UserError (exit 2) naming where
// the offending value was written; a legal but suspicious value (a negative stiffness) is told
// on stderr.
void check_parameter_values(const Model& model);

struct Data {
  explicit Data(const Model& model);
  Eigen::MatrixXd mass_matrix;  // M
  Eigen::VectorXd forces;       // f, so that M qdd = f
  Eigen::VectorXd mass_times_acceleration;  // M qdd (compute_mass_times_acceleration)
  Eigen::VectorXd acceleration;             // qdd = M^-1 f (compute_forward_dynamics)
  Eigen::LDLT<Eigen::MatrixXd> mass_factorization;  // of M, where the model has no forward_dynamics
  Eigen::MatrixXd dforces_dq, dforces_dqd, dMqdd_dq, dforces_du;
  double kinetic_energy = 0, potential_energy = 0;
  Eigen::MatrixXd output_position;          // 3 x nout
  Eigen::MatrixXd output_rotation;          // 3 x 3*nout (block k is frame k's rotation)
  Eigen::MatrixXd output_velocity;          // 3 x nout
  Eigen::MatrixXd output_angular_velocity;  // 3 x nout
  Eigen::MatrixXd output_jacobian;          // 6 x nq*nout (block k)
  Eigen::MatrixXd frame_position;           // 3 x nframes
  Eigen::MatrixXd frame_rotation;           // 3 x 3*nframes
  Eigen::VectorXd frame_rest_length;        // nframes (beam node frames: the element length)
};

void compute_dynamics(const Model& model, Data& data, double t, const Eigen::VectorXd& q,
                      const Eigen::VectorXd& qd, const Eigen::VectorXd& u);
// M qdd and f at one state: without forming M (a Newton-Euler pass with the accelerations, linear
// in the frames) when the model has that entry, else from compute_dynamics. Returns whether
// data.mass_matrix was computed too.
bool compute_mass_times_acceleration(const Model& model, Data& data, double t, const Eigen::VectorXd& q,
                                     const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                                     const Eigen::VectorXd& u);
// qdd = M^-1 f at one state, into data.acceleration: by the model's straight-line factorization
// when it has that entry (rigid robots: no general LDL^T of a dynamic matrix), else from
// compute_dynamics and data.mass_factorization. Returns whether data.mass_matrix (and the
// factorization) were computed too.
bool compute_forward_dynamics(const Model& model, Data& data, double t, const Eigen::VectorXd& q,
                              const Eigen::VectorXd& qd, const Eigen::VectorXd& u);
void compute_jacobians(const Model& model, Data& data, double t, const Eigen::VectorXd& q,
                       const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                       const Eigen::VectorXd& u);
// Both of the above at one state (one kinematics pass when the model has the fused entry point).
void compute_dynamics_and_jacobians(const Model& model, Data& data, double t, const Eigen::VectorXd& q,
                                    const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                                    const Eigen::VectorXd& u);
void compute_energy(const Model& model, Data& data, double t, const Eigen::VectorXd& q,
                    const Eigen::VectorXd& qd);
void compute_outputs(const Model& model, Data& data, double t, const Eigen::VectorXd& q,
                     const Eigen::VectorXd& qd);
// Every frame's pose (model.nframes > 0).
void compute_frames(const Model& model, Data& data, double t, const Eigen::VectorXd& q);
// Only output_position and output_rotation, from the frames' poses when every output is a frame
// (on planar3r_flexible 254 operations against outputs()' 1822 with its velocities and
// Jacobians), else from compute_outputs. For the tool point at every Newton iteration and row.
void compute_output_poses(const Model& model, Data& data, double t, const Eigen::VectorXd& q,
                          const Eigen::VectorXd& qd);

}  // namespace robomill
