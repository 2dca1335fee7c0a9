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

// A mode along a unit direction d of the ground axes (an impact test's mode shape at the tool
// point): its receptance is d d^T / (k - m w^2 + i c w), its modal force d . F.
struct DirectedMode {
  Mode mode;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // unit
  // The measured residue (m/N) when the mode was given by one, else 0: the FRF methods (ZOA) use
  // it as measured; the state-space and time-domain methods use `mode`, its real-mode form.
  std::complex<double> residue = 0;
  // The receptance of this mode alone at w (rad/s), scalar (times d d^T).
  std::complex<double> receptance(double w) const;
};

// Modes in x, in y and along 3-D directions ([dynamics] modes); the tool displacement is the sum
// of each mode's coordinate times its direction.
struct ModalDynamics {
  std::vector<Mode> x, y;
  std::vector<DirectedMode> directed;
  int size() const { return int(x.size() + y.size() + directed.size()); }
  // Every mode with its direction: the x modes first, then the y ones, then the directed ones.
  std::vector<DirectedMode> all() const;
  double max_natural_frequency() const;  // rad/s, 0 without modes
  double min_natural_frequency() const;  // rad/s
  // The 3 x 3 receptance at w (rad/s), m/N.
  Eigen::Matrix3cd receptance(double w) const;
};

// A mode from a measured residue R (m/N, of H = R/(iw - lambda) + conj(R)/(iw - conj(lambda))):
// a real mode of modal mass m has R = -i / (2 m w_d), so m = 1 / (2 w_d |R|), which keeps the
// resonance peak |R| / (zeta w). UserError for R zero, not finite or with Im R >= 0 (a negative
// modal mass). R's real part (a complex mode) is what the state-space and time-domain methods
// cannot hold: they refuse a residue more than max_residue_phase_error from -90 degrees
// (residue_phase_error), and drop the real part below it; ZOA uses R as measured.
constexpr double max_residue_phase_error = 5 * M_PI / 180;
inline double residue_phase_error(std::complex<double> residue) { return std::abs(std::arg(residue) + M_PI / 2); }
Mode mode_from_residue(double frequency_hz, double damping_ratio, std::complex<double> residue);

// The linearized dynamics at the tool point as a first-order system, for a modal tool or for any
// linear model (a linearized robot under control): y' = A y + B f, the tool displacement in the
// cutting plane X = C y (its components `directions`, 0: x, 1: y, in the StabilityProblem's axes),
// and the regenerative force per unit axial depth f = K(t) (X(t) - X(t - tau)).
struct LinearCuttingSystem {
  Eigen::MatrixXd A, B, C;      // d x d, d x p, p x d
  std::vector<int> directions;  // p entries
  int states() const { return int(A.rows()); }
  bool empty() const { return A.size() == 0; }
};
// A straight cut in Altintas' convention: feed along +x, tool turning clockwise, immersion angle
// phi clockwise from +y, chip thickness f sin(phi) for phi in [phi_start, phi_exit].
struct StabilityProblem {
  ModalDynamics modes;
  LinearCuttingSystem system;  // when given, the dynamics instead of `modes`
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
// The same from any in-plane receptance G(w) (2 x 2, m/N; a measured FRF interpolated), the
// chatter frequencies scanned over [w_lo, w_hi] rad/s.
std::vector<double> zoa_critical_depth(const StabilityProblem& p, const std::vector<double>& speeds, double w_lo,
                                       double w_hi, const std::function<Eigen::Matrix2cd(double)>& receptance,
                                       const ZoaSettings& settings = {});

// y = [q; q'] of the modes, C sums the modal coordinates of each direction, B = [0; M^-1 C^T].
LinearCuttingSystem state_space(const ModalDynamics& modes);
// The problem's `system` if it has one, else the state space of its modes.
LinearCuttingSystem cutting_system(const StabilityProblem& p);

// Eigenvalues of the n x n upper Hessenberg matrix h (column-major, leading dimension ld; it is
// overwritten) by Francis double-shift QR, in no particular order, complex pairs adjacent, each
// exact for a matrix within about eps ||h|| of h (so the largest in modulus to working accuracy,
// not the tiny ones to full relative accuracy). False if they did not converge in 40 n iterations.
bool hessenberg_eigenvalues(double* h, int ld, int n, std::complex<double>* eigenvalues);

// LU of H - shift I for an upper Hessenberg H (one elimination per column), for the inverse
// iteration that gives the dominant Ritz vector.
struct HessenbergLU {
  Eigen::MatrixXcd U;
  std::vector<std::complex<double>> lower;
  std::vector<char> swapped;
  void compute(const Eigen::MatrixXd& H, int k, std::complex<double> shift);
  void solve(Eigen::VectorXcd& y) const;
};

// The discrete map of one tooth period that semi- and full discretization share: on interval i of
// m, y_{i+1} = P_i y_i + Q0_i X_{i-m} + Q1_i X_{i+1-m} (X_j = C y_j), acting on the state
// [y_i; X_{i-1}; ...; X_{i-m}]. Its eigenvalues are the characteristic multipliers.
class DelayMapStability {
 public:
  virtual ~DelayMapStability() = default;
  // Per speed (rad/s): what does not depend on the depth.
  virtual void set_speed(double speed) = 0;
  // Largest characteristic multiplier (|mu| > 1: unstable) at the current speed.
  std::complex<double> dominant_multiplier(double depth);
  // The monodromy matrix itself (dense, for checks).
  Eigen::MatrixXd monodromy(double depth);
  int dimension() const { return D_; }

 protected:
  DelayMapStability(const StabilityProblem& p, int intervals);
  virtual void set_depth(double depth) = 0;  // fills P_, Q0_, Q1_
  // The directional matrix per unit depth at the kept directions (p x p) from a 2 x 2 one.
  void restrict(const Eigen::Matrix2d& K, Eigen::MatrixXd& out) const;
  const StabilityProblem problem_;
  LinearCuttingSystem sys_;
  int m_ = 0, d_ = 0, p_ = 0, D_ = 0;
  std::vector<Eigen::MatrixXd> P_, Q0_, Q1_;

 private:
  void apply_monodromy(const double* in, double* out);  // D values each
  Eigen::MatrixXd V_, H_;
  Eigen::MatrixXd hessenberg_;
  Eigen::VectorXcd ritz_values_, ritz_vector_;
  Eigen::VectorXd arnoldi_w_;
  HessenbergLU ritz_lu_;
  Eigen::VectorXd gram_;
  Eigen::VectorXd z_, w_;
};

// Semi-discretization (first order in the delayed term, Insperger & Stepan 2004): m intervals per
// tooth period, the periodic coefficients averaged over each, the delayed term interpolated
// linearly, and the exact solution of each interval's constant-coefficient ODE.
struct SdmSettings {
  int intervals = 40;
};
// Workspace of matrix_exponential, so that the SDM's thousands of small exponentials allocate nothing.
struct ExpmWorkspace {
  Eigen::MatrixXd X, X2, X4, X6, U, V, sum;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
};

class SdmWorkspace : public DelayMapStability {
 public:
  SdmWorkspace(const StabilityProblem& p, const SdmSettings& s);
  void set_speed(double speed) override;  // directional matrices averaged over each interval

 private:
  void set_depth(double depth) override;
  double dt_ = 0;
  std::vector<Eigen::Matrix2d> K_;  // per interval, averaged directional matrix (per unit depth)
  std::vector<char> free_;          // per interval: no tooth cuts (its map is e^{A dt})
  Eigen::MatrixXd Z_, expZ_, Kp_, BK_, free_map_;
  ExpmWorkspace expm_;
};

// Full discretization (Ding, Zhu, Zhang & Ding, IJMTM 50 (2010) 502-509): the constant part A is
// integrated exactly once per speed; on each interval the periodic term K(t)(X(t) - X(t - tau)) is
// interpolated linearly between its values at the interval's ends, which makes each interval's
// map the solution of a small linear system instead of a matrix exponential.
struct FdmSettings {
  int intervals = 40;
};

class FdmWorkspace : public DelayMapStability {
 public:
  FdmWorkspace(const StabilityProblem& p, const FdmSettings& s);
  void set_speed(double speed) override;  // e^{A h} and its two integrals, K at the nodes

 private:
  void set_depth(double depth) override;
  std::vector<Eigen::MatrixXd> K_;  // m + 1 nodes, p x p per unit depth (K_m = K_0)
  Eigen::MatrixXd Phi0_, G0B_, G1B_, CPhi0_;  // e^{A h}, (Gamma0 - Gamma1) B, Gamma1 B, C e^{A h}
  Eigen::MatrixXd U_, W_, US_, CX_;  // set_depth's workspace (d x p, d x p, d x p, p)
};

// Critical depth at the current speed by bisection on |mu| = 1 up to depth_max (returned when
// stable there); `flip`: the boundary's multiplier is real and negative (period doubling).
double critical_depth(DelayMapStability& ws, double depth_max, double tolerance, bool* flip = nullptr);
inline double sdm_critical_depth(SdmWorkspace& ws, double depth_max, double tolerance, bool* flip = nullptr) {
  return critical_depth(ws, depth_max, tolerance, flip);
}

enum class DiscretizationMethod { semi, full };
// Spectral radius on a speed x depth grid (rows: speeds), threads over speeds.
Eigen::MatrixXd lobes_grid(const StabilityProblem& p, DiscretizationMethod method, int intervals,
                           const std::vector<double>& speeds, const std::vector<double>& depths,
                           int threads = 2, Eigen::MatrixXi* flip = nullptr);
inline Eigen::MatrixXd sdm_grid(const StabilityProblem& p, const SdmSettings& s, const std::vector<double>& speeds,
                                const std::vector<double>& depths, int threads = 2, Eigen::MatrixXi* flip = nullptr) {
  return lobes_grid(p, DiscretizationMethod::semi, s.intervals, speeds, depths, threads, flip);
}

// Critical depth per speed from a grid of spectral radii (first crossing of 1, interpolated);
// depth_max where the grid stays stable.
std::vector<double> critical_depths_from_grid(const Eigen::MatrixXd& radius,
                                              const std::vector<double>& depths);

// Matrix exponential (scaling and squaring with a degree-6 Pade approximant).
void matrix_exponential(const Eigen::MatrixXd& A, Eigen::MatrixXd& result, ExpmWorkspace& work);
void matrix_exponential(const Eigen::MatrixXd& A, Eigen::MatrixXd& result);

}  // namespace robomill::milling
