#pragma once
// Stability lobes of a straight milling cut with a modal tool (Eq. 3): zero-order approximation
// (Altintas & Budak 1995), semi-discretization (Insperger & Stepan 2004) and time-domain
// simulation with the chatter metric (lobes_time_domain.cpp). Spindle speeds are in rad/s here.
#include <Eigen/Dense>
#include <complex>
#include <functional>
#include <string>
#include <vector>

namespace robomill::milling {

// One mode of Eq. 3 at the tool point: m q'' + c q' + k q = f.
struct Mode {
  double mass = 0;       // kg
  double damping = 0;    // N s/m
  double stiffness = 0;  // N/m
  double natural_frequency() const { return std::sqrt(stiffness / mass); }  // rad/s
};
Mode mode_from_modal(double frequency_hz, double damping_ratio, double stiffness);
Mode mode_from_mass(double frequency_hz, double damping_ratio, double mass);

// Modes in x and in y; the tool displacement in a direction is the sum of its modal coordinates.
struct ModalDynamics {
  std::vector<Mode> x, y;
  int size() const { return int(x.size() + y.size()); }
};

// A straight cut in Altintas' convention: feed along +x, tool turning clockwise, immersion angle
// phi clockwise from +y, chip thickness f sin(phi) for phi in [phi_start, phi_exit].
struct StabilityProblem {
  ModalDynamics modes;
  int teeth = 2;
  double Kt = 0, Kn = 0;  // N/m^2: tangential and radial (normal) shear coefficients
  double phi_start = 0, phi_exit = M_PI;
};
// Entry and exit angles for radial depth a_r on a tool of diameter D (up- or down-milling).
void immersion_angles(double radial_depth, double diameter, bool up_milling, double& phi_start,
                      double& phi_exit);

// Mean directional factors [alpha] of Altintas & Budak (2x2, x then y).
Eigen::Matrix2d mean_directional_factors(const StabilityProblem& p);

// Zero-order approximation: critical axial depth (m) at each spindle speed (rad/s).
struct ZoaSettings {
  int frequencies = 20000;  // chatter frequencies scanned, log-spaced around the modes
};
std::vector<double> zoa_critical_depth(const StabilityProblem& p, const std::vector<double>& speeds,
                                       const ZoaSettings& settings = {});

// Semi-discretization (first order in the delayed term, Insperger & Stepan 2004): m intervals per
// tooth period; the monodromy matrix acts on [q, q', X(t_i - dt), ..., X(t_i - tau)].
struct SdmSettings {
  int intervals = 40;
};
// Workspace of matrix_exponential, so that the SDM's thousands of small exponentials allocate nothing.
struct ExpmWorkspace {
  Eigen::MatrixXd X, X2, X4, X6, U, V, sum;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
};

class SdmWorkspace {
 public:
  SdmWorkspace(const StabilityProblem& p, const SdmSettings& s);
  // Per speed: directional matrices averaged over each interval.
  void set_speed(double speed);
  // Largest characteristic multiplier (|mu| > 1: unstable) at the current speed.
  std::complex<double> dominant_multiplier(double depth);
  // The monodromy matrix itself (dense, for checks).
  Eigen::MatrixXd monodromy(double depth);
  int dimension() const { return D_; }

 private:
  const StabilityProblem problem_;
  SdmSettings settings_;
  int n_ = 0, d_ = 0, p_ = 0, D_ = 0;
  Eigen::MatrixXd S_;      // p x n: modal coordinates -> tool displacement components
  Eigen::VectorXd mass_, damping_, stiffness_;
  std::vector<int> directions_;  // displacement components kept (0: x, 1: y)
  double dt_ = 0;
  std::vector<Eigen::Matrix2d> K_;  // per interval, averaged directional matrix (per unit depth)
  void set_depth(double depth);
  void apply_monodromy(const Eigen::VectorXd& in, Eigen::VectorXd& out);
  Eigen::MatrixXd Z_, expZ_, V_, H_;
  ExpmWorkspace expm_;
  Eigen::MatrixXd Kp_, SK_;
  std::vector<Eigen::MatrixXd> P_, Q0_, Q1_;  // per interval: y' = P y + Q0 X_oldest + Q1 X_next
  Eigen::VectorXd z_, w_;
};
double sdm_critical_depth(SdmWorkspace& ws, double depth_max, double tolerance, bool* flip = nullptr);

// Spectral radius on a speed x depth grid (rows: speeds), threads over speeds.
Eigen::MatrixXd sdm_grid(const StabilityProblem& p, const SdmSettings& s,
                         const std::vector<double>& speeds, const std::vector<double>& depths,
                         int threads = 2, Eigen::MatrixXi* flip = nullptr);

// Critical depth per speed from a grid of spectral radii (first crossing of 1, interpolated);
// depth_max where the grid stays stable.
std::vector<double> critical_depths_from_grid(const Eigen::MatrixXd& radius,
                                              const std::vector<double>& depths);

// Matrix exponential (scaling and squaring with a degree-6 Pade approximant).
void matrix_exponential(const Eigen::MatrixXd& A, Eigen::MatrixXd& result, ExpmWorkspace& work);
void matrix_exponential(const Eigen::MatrixXd& A, Eigen::MatrixXd& result);

}  // namespace robomill::milling
