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
    : problem_(p), settings_(s) {
  if (s.intervals < 2) throw UserError("semi-discretization needs at least 2 intervals");
  if (p.teeth < 1) throw UserError("stability: the tool needs teeth");
  n_ = p.modes.size();
  if (n_ == 0) throw UserError("stability: the tool has no modes");
  if (!p.modes.x.empty()) directions_.push_back(0);
  if (!p.modes.y.empty()) directions_.push_back(1);
  p_ = int(directions_.size());
  d_ = 2 * n_;
  D_ = d_ + p_ * s.intervals;
  S_ = Eigen::MatrixXd::Zero(p_, n_);
  mass_.resize(n_), damping_.resize(n_), stiffness_.resize(n_);
  int r = 0;
  for (int dir = 0; dir < 2; ++dir)
    for (const auto& m : dir == 0 ? p.modes.x : p.modes.y) {
      mass_[r] = m.mass, damping_[r] = m.damping, stiffness_[r] = m.stiffness;
      S_(std::find(directions_.begin(), directions_.end(), dir) - directions_.begin(), r) = 1;
      ++r;
    }
  Z_ = Eigen::MatrixXd::Zero(d_ + 2 * p_, d_ + 2 * p_);
  P_.assign(s.intervals, Eigen::MatrixXd(d_, d_));
  Q0_.assign(s.intervals, Eigen::MatrixXd(d_, p_));
  Q1_.assign(s.intervals, Eigen::MatrixXd(d_, p_));
  z_.resize(D_), w_.resize(D_);
}

void SdmWorkspace::set_speed(double speed) {
  if (!(speed > 0)) throw UserError("spindle speed must be positive");
  const int m = settings_.intervals, N = problem_.teeth;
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
}

void SdmWorkspace::set_depth(double depth) {
  const int m = settings_.intervals, d = d_, p = p_, n = n_;
  Kp_.resize(p, p);
  SK_.resize(n, p);
  Eigen::MatrixXd& Kp = Kp_;
  for (int i = 0; i < m; ++i) {
    for (int r = 0; r < p; ++r)
      for (int c = 0; c < p; ++c) Kp(r, c) = K_[i](directions_[r], directions_[c]);
    // M q'' + C q' + K q = S^T w Kp (S q - X(t - tau))
    Z_.setZero();
    auto A = Z_.topLeftCorner(d, d);
    A.topRightCorner(n, n).setIdentity();
    SK_.noalias() = S_.transpose() * Kp;  // preallocated: thousands of these per lobe diagram
    A.bottomLeftCorner(n, n).noalias() = depth * SK_ * S_;
    A.bottomLeftCorner(n, n).diagonal() -= stiffness_;
    A.bottomRightCorner(n, n).diagonal() = -damping_;
    Z_.block(n, d, n, p) = -depth * SK_;
    for (int r = 0; r < n; ++r) Z_.block(n + r, 0, 1, d + p) /= mass_[r];
    Z_.topLeftCorner(d, d + p) *= dt_;
    Z_.block(d, d + p, p, p).setIdentity();  // the delayed term's slope over the interval
    matrix_exponential(Z_, expZ_, expm_);
    P_[i] = expZ_.topLeftCorner(d, d);
    Q1_[i] = expZ_.block(0, d + p, d, p);
    Q0_[i] = expZ_.block(0, d, d, p) - Q1_[i];
  }
}

void SdmWorkspace::apply_monodromy(const Eigen::VectorXd& in, Eigen::VectorXd& out) {
  // state [y (d); X(t_i - dt); ...; X(t_i - m dt)], one interval at a time
  const int m = settings_.intervals, d = d_, p = p_, n = n_;
  z_ = in;
  for (int i = 0; i < m; ++i) {
    const auto y = z_.head(d);
    w_.head(d).noalias() = P_[i] * y + Q0_[i] * z_.segment(d + (m - 1) * p, p);
    if (m >= 2)
      w_.head(d).noalias() += Q1_[i] * z_.segment(d + (m - 2) * p, p);
    else
      w_.head(d).noalias() += Q1_[i] * (S_ * y.head(n));
    w_.segment(d + p, (m - 1) * p) = z_.segment(d, (m - 1) * p);
    w_.segment(d, p).noalias() = S_ * y.head(n);
    z_.swap(w_);
  }
  out = z_;
}

Eigen::MatrixXd SdmWorkspace::monodromy(double depth) {
  set_depth(depth);
  Eigen::MatrixXd phi(D_, D_);
  Eigen::VectorXd e(D_), col(D_);
  for (int j = 0; j < D_; ++j) {
    e.setZero();
    e[j] = 1;
    apply_monodromy(e, col);
    phi.col(j) = col;
  }
  return phi;
}

std::complex<double> SdmWorkspace::dominant_multiplier(double depth) {
  // Arnoldi on the monodromy map: the few multipliers near the unit circle converge in a small
  // Krylov space (the others of a retarded delay equation cluster at zero). The basis grows until
  // the dominant Ritz pair's residual is small; at full size the answer is exact.
  set_depth(depth);
  const int D = D_;
  int k = std::min(D, 12);
  V_.resize(D, std::min(D, 64) + 1);
  H_.setZero(std::min(D, 64) + 1, std::min(D, 64));
  for (int i = 0; i < D; ++i) V_(i, 0) = 1.0 + 0.5 * std::sin(1.7 * i + 0.3);
  V_.col(0).normalize();
  int built = 0;
  std::complex<double> best = 0;
  Eigen::VectorXd w(D);
  while (true) {
    for (int j = built; j < k; ++j) {
      apply_monodromy(V_.col(j), w);
      for (int pass = 0; pass < 2; ++pass)  // classical Gram-Schmidt, twice
        for (int i = 0; i <= j; ++i) {
          double h = V_.col(i).dot(w);
          H_(i, j) += h;
          w -= h * V_.col(i);
        }
      double beta = w.norm();
      H_(j + 1, j) = beta;
      if (beta < 1e-14 * H_.col(j).norm()) {  // invariant subspace: Ritz values are exact
        k = j + 1;
        break;
      }
      V_.col(j + 1) = w / beta;
    }
    built = k;
    Eigen::EigenSolver<Eigen::MatrixXd> es(H_.topLeftCorner(k, k), true);
    const auto& ev = es.eigenvalues();
    int b = 0;
    for (int i = 1; i < k; ++i)
      if (std::abs(ev[i]) > std::abs(ev[b])) b = i;
    best = ev[b];
    const Eigen::VectorXcd y = es.eigenvectors().col(b);
    double residual = std::abs(H_(k, k - 1)) * std::abs(y[k - 1]) / y.norm();
    if (k >= D || k >= 64 || residual <= 1e-10 * std::max(std::abs(best), 1e-3)) break;
    k = std::min({D, 64, k + 8});
  }
  return best;
}

double sdm_critical_depth(SdmWorkspace& ws, double depth_max, double tolerance, bool* flip) {
  auto mu = ws.dominant_multiplier(depth_max);
  if (std::abs(mu) < 1) {
    if (flip) *flip = false;
    return depth_max;
  }
  double lo = 0, hi = depth_max;
  while (hi - lo > tolerance) {
    double mid = 0.5 * (lo + hi);
    auto m = ws.dominant_multiplier(mid);
    if (std::abs(m) >= 1)
      hi = mid, mu = m;
    else
      lo = mid;
  }
  if (flip) *flip = std::abs(mu.imag()) < 1e-6 * std::abs(mu) && mu.real() < 0;
  return 0.5 * (lo + hi);
}

Eigen::MatrixXd sdm_grid(const StabilityProblem& p, const SdmSettings& s,
                         const std::vector<double>& speeds, const std::vector<double>& depths,
                         int threads, Eigen::MatrixXi* flip) {
  Eigen::MatrixXd radius(speeds.size(), depths.size());
  if (flip) flip->setZero(speeds.size(), depths.size());
  threads = std::max(1, threads);
  auto work = [&](int t) {
    SdmWorkspace ws(p, s);
    for (size_t i = t; i < speeds.size(); i += threads) {
      ws.set_speed(speeds[i]);
      for (size_t j = 0; j < depths.size(); ++j) {
        auto mu = ws.dominant_multiplier(depths[j]);
        radius(i, j) = std::abs(mu);
        if (flip) (*flip)(i, j) = std::abs(mu.imag()) < 1e-6 * std::abs(mu) && mu.real() < 0;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (auto& th : pool) th.join();
  return radius;
}

std::vector<double> critical_depths_from_grid(const Eigen::MatrixXd& radius,
                                              const std::vector<double>& depths) {
  std::vector<double> out(radius.rows(), depths.back());
  for (int i = 0; i < radius.rows(); ++i)
    for (int j = 0; j < radius.cols(); ++j)
      if (radius(i, j) >= 1) {
        if (j == 0) {
          out[i] = depths[0];
        } else {
          double r0 = radius(i, j - 1), r1 = radius(i, j);
          out[i] = depths[j - 1] + (1 - r0) / (r1 - r0) * (depths[j] - depths[j - 1]);
        }
        break;
      }
  return out;
}

}  // namespace robomill::milling
