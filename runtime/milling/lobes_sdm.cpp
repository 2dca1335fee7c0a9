// Semi-discretization of the milling delay equation (Insperger & Stepan, IJNME 61 (2004) 117-141):
// on each of m intervals per tooth period the periodic coefficients are replaced by their average
// and the delayed displacement by its linear interpolation; the exact solution of the resulting
// constant-coefficient ODE gives a linear map, and the product of the m maps over a period is the
// monodromy matrix whose eigenvalues are the characteristic multipliers.
#include <algorithm>
#include <cmath>
#include <thread>

#include "core/error.hpp"
#include "milling/lobes.hpp"

namespace robomill::milling {
namespace {

// Integral over [a, b] of the directional matrix per unit depth: F = w K(phi) (X(t) - X(t - tau)),
// from Fx = -Ft cos - Fr sin, Fy = Ft sin - Fr cos and h = sin * dx + cos * dy (Altintas).
Eigen::Matrix2d directional_integral(double Kt, double Kn, double a, double b) {
  auto prim = [&](double f) {
    double s2 = f / 2 - std::sin(2 * f) / 4, c2 = f / 2 + std::sin(2 * f) / 4;
    double sc = (1 - std::cos(2 * f)) / 4;
    Eigen::Matrix2d P;
    P << -(Kt * sc + Kn * s2), -(Kt * c2 + Kn * sc), Kt * s2 - Kn * sc, Kt * sc - Kn * c2;
    return P;
  };
  return prim(b) - prim(a);
}

}  // namespace

namespace {
// The same Pade approximant on fixed-size matrices: the 1- and 2-direction single-mode tools give
// 4 x 4 and 8 x 8 interval matrices, where Eigen's fixed sizes are several times faster.
template <int N>
void matrix_exponential_fixed(const Eigen::MatrixXd& A, Eigen::MatrixXd& result) {
  using Mat = Eigen::Matrix<double, N, N>;
  const double c[7] = {1.0, 0.5, 5.0 / 44, 1.0 / 66, 1.0 / 792, 1.0 / 15840, 1.0 / 665280};
  const double norm = A.cwiseAbs().colwise().sum().maxCoeff();
  const int s = norm > 0.5 ? int(std::ceil(std::log2(norm / 0.5))) : 0;
  const Mat X = A * std::ldexp(1.0, -s);
  const Mat X2 = X * X, X4 = X2 * X2, X6 = X4 * X2;
  const Mat I = Mat::Identity();
  const Mat U = X * (c[1] * I + c[3] * X2 + c[5] * X4);
  const Mat V = c[0] * I + c[2] * X2 + c[4] * X4 + c[6] * X6;
  Mat E = (V - U).partialPivLu().solve(V + U);
  for (int i = 0; i < s; ++i) E = (E * E).eval();
  result = E;
}
}  // namespace

void matrix_exponential(const Eigen::MatrixXd& A, Eigen::MatrixXd& result, ExpmWorkspace& w) {
  if (A.rows() == 4) return matrix_exponential_fixed<4>(A, result);
  if (A.rows() == 8) return matrix_exponential_fixed<8>(A, result);
  // Degree-6 Pade approximant after scaling to a 1-norm below 1/2 (error below 1e-16 there).
  const double c[7] = {1.0, 0.5, 5.0 / 44, 1.0 / 66, 1.0 / 792, 1.0 / 15840, 1.0 / 665280};
  const double norm = A.cwiseAbs().colwise().sum().maxCoeff();
  const int s = norm > 0.5 ? int(std::ceil(std::log2(norm / 0.5))) : 0;
  w.X = A * std::ldexp(1.0, -s);
  w.X2.noalias() = w.X * w.X;
  w.X4.noalias() = w.X2 * w.X2;
  w.X6.noalias() = w.X4 * w.X2;
  w.sum = c[3] * w.X2 + c[5] * w.X4;
  w.sum.diagonal().array() += c[1];
  w.U.noalias() = w.X * w.sum;
  w.V = c[2] * w.X2 + c[4] * w.X4 + c[6] * w.X6;
  w.V.diagonal().array() += c[0];
  w.sum = w.V - w.U;
  w.lu.compute(w.sum);
  w.sum = w.V + w.U;
  result = w.lu.solve(w.sum);
  for (int i = 0; i < s; ++i) {
    w.X.noalias() = result * result;
    result.swap(w.X);
  }
}

void matrix_exponential(const Eigen::MatrixXd& A, Eigen::MatrixXd& result) {
  ExpmWorkspace w;
  matrix_exponential(A, result, w);
}

SdmWorkspace::SdmWorkspace(const StabilityProblem& p, const SdmSettings& s)
    : DelayMapStability(p, s.intervals) {
  if (s.intervals < 2) throw UserError("semi-discretization needs at least 2 intervals");
  Z_ = Eigen::MatrixXd::Zero(d_ + 2 * p_, d_ + 2 * p_);
}

void SdmWorkspace::set_speed(double speed) {
  if (!(speed > 0)) throw UserError("spindle speed must be positive");
  const int m = m_, N = problem_.teeth;
  const double tau = 2 * M_PI / (N * speed);
  dt_ = tau / m;
  K_.assign(m, Eigen::Matrix2d::Zero());
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < N; ++j) {
      double a = speed * i * dt_ + 2 * M_PI * j / N, b = a + speed * dt_;
      for (int q = -1; q <= 2; ++q) {  // engagement windows phi_start..phi_exit + 2 pi q
        double lo = std::max(a, problem_.phi_start + 2 * M_PI * q);
        double hi = std::min(b, problem_.phi_exit + 2 * M_PI * q);
        if (hi > lo) K_[i] += directional_integral(problem_.Kt, problem_.Kn, lo, hi);
      }
    }
  for (auto& k : K_) k /= speed * dt_;  // average over the interval
  // Intervals with no tooth in the cut map by e^{A dt} whatever the depth: computed once here, and
  // set_depth skips them (three quarters of the period for one tooth at half immersion).
  free_.assign(m, 0);
  bool have_free = false;
  for (int i = 0; i < m; ++i) {
    free_[i] = K_[i].isZero(0.0);
    if (!free_[i]) continue;
    if (!have_free) {
      Eigen::MatrixXd Adt = sys_.A * dt_;
      matrix_exponential(Adt, free_map_, expm_);
      have_free = true;
    }
    P_[i] = free_map_;
    Q0_[i].setZero(d_, p_);
    Q1_[i].setZero(d_, p_);
  }
}

void SdmWorkspace::set_depth(double depth) {
  const int d = d_, p = p_;
  for (int i = 0; i < m_; ++i) {
    if (free_[i]) continue;  // set by set_speed
    restrict(K_[i], Kp_);
    // y' = (A + w B K C) y - w B K X(t - tau), X(t - tau) linear over the interval
    BK_.noalias() = depth * sys_.B * Kp_;  // preallocated: thousands of these per lobe diagram
    Z_.setZero();
    Z_.topLeftCorner(d, d) = sys_.A;
    Z_.topLeftCorner(d, d).noalias() += BK_ * sys_.C;
    Z_.block(0, d, d, p) = -BK_;
    Z_.topLeftCorner(d, d + p) *= dt_;
    Z_.block(d, d + p, p, p).setIdentity();  // the delayed term's slope over the interval
    matrix_exponential(Z_, expZ_, expm_);
    P_[i] = expZ_.topLeftCorner(d, d);
    Q1_[i] = expZ_.block(0, d + p, d, p);
    Q0_[i] = expZ_.block(0, d, d, p) - Q1_[i];
  }
}

}  // namespace robomill::milling
