// What semi- and full discretization share: the cutting system in state-space form, the map of
// one tooth period on [y_i; X_{i-1}; ...; X_{i-m}], its dominant multiplier by Arnoldi, the
// critical-depth bisection and the speed x depth grid.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>

#include "core/error.hpp"
#include "milling/lobes.hpp"

namespace robomill::milling {

bool hessenberg_eigenvalues(double* h, int ld, int n, std::complex<double>* eigenvalues) {
  // Francis double-shift QR (Golub & Van Loan, Alg. 7.5.2) on the active window [l, hi] only:
  // without the Schur form or its vectors the rows above and the columns right of the window are
  // never needed, and the eigenvalues deflate off its bottom one or two at a time. A subdiagonal
  // entry is dropped when it is below eps ||H||, a change of H as large as the QR's own round-off:
  // the eigenvalues of the modulus of ||H|| (the dominant one, here) keep their accuracy, and the
  // cluster near zero of a delay equation's multipliers deflates without resolving its tiny values
  // to full relative precision.
  auto a = [h, ld](int r, int c) -> double& { return h[r + c * ld]; };
  const double eps = std::numeric_limits<double>::epsilon();
  double norm = 0;
  for (int c = 0; c < n; ++c)
    for (int r = 0; r <= std::min(c + 1, n - 1); ++r) norm += std::abs(a(r, c));
  const double negligible = std::max(eps * norm, std::numeric_limits<double>::min());
  int hi = n - 1, iter = 0, total = 0;
  while (hi >= 0) {
    int l = hi;
    for (; l > 0; --l) {  // a negligible subdiagonal entry splits the window
      if (std::abs(a(l, l - 1)) <= negligible) {
        a(l, l - 1) = 0;
        break;
      }
    }
    if (l == hi) {  // a 1 x 1 block
      eigenvalues[hi] = a(hi, hi);
      --hi, iter = 0;
      continue;
    }
    if (l == hi - 1) {  // a 2 x 2 block: its two eigenvalues in closed form
      const double p = a(hi - 1, hi - 1), q = a(hi - 1, hi), r = a(hi, hi - 1), s = a(hi, hi);
      const double half = 0.5 * (p - s), disc = half * half + q * r;
      if (disc >= 0) {
        const double z = half + std::copysign(std::sqrt(disc), half);
        eigenvalues[hi - 1] = s + z;
        eigenvalues[hi] = z == 0 ? s : s - q * r / z;  // mu1 mu2 = -q r for mu = lambda - s
      } else {
        eigenvalues[hi - 1] = std::complex<double>(s + half, std::sqrt(-disc));
        eigenvalues[hi] = std::conj(eigenvalues[hi - 1]);
      }
      hi -= 2, iter = 0;
      continue;
    }
    if (++total > 40 * n) return false;
    ++iter;
    // The shifts: the trailing 2 x 2 block's eigenvalues (their sum and product), or the classic
    // exceptional pair every tenth iteration without deflation.
    double sum, product;
    if (iter % 10 == 0) {
      const double e = std::abs(a(hi, hi - 1)) + std::abs(a(hi - 1, hi - 2));
      sum = 1.5 * e, product = e * e;
    } else {
      sum = a(hi - 1, hi - 1) + a(hi, hi);
      product = a(hi - 1, hi - 1) * a(hi, hi) - a(hi - 1, hi) * a(hi, hi - 1);
    }
    // First column of (H - s1 I)(H - s2 I) in the window, then chase the bulge down.
    double x = a(l, l) * a(l, l) + a(l, l + 1) * a(l + 1, l) - sum * a(l, l) + product;
    double y = a(l + 1, l) * (a(l, l) + a(l + 1, l + 1) - sum);
    double z = a(l + 1, l) * a(l + 2, l + 1);
    for (int k = l; k <= hi - 1; ++k) {
      const bool three = k <= hi - 2;  // a 3-reflector, or the last 2-reflector
      if (k > l) {
        x = a(k, k - 1), y = a(k + 1, k - 1), z = three ? a(k + 2, k - 1) : 0;
      }
      const double scale = std::abs(x) + std::abs(y) + std::abs(z);
      if (scale == 0) continue;
      const double inverse = 1 / scale;
      x *= inverse, y *= inverse, z *= inverse;
      const double alpha = -std::copysign(std::sqrt(x * x + y * y + z * z), x);
      // P = I - beta v v^T with v = (x - alpha, y, z), P (x, y, z) = (alpha, 0, 0)
      const double v0 = x - alpha, v1 = y, v2 = z, beta = 1 / (alpha * (alpha - x));  // 2 / |v|^2
      if (k > l) {
        a(k, k - 1) = alpha * scale, a(k + 1, k - 1) = 0;
        if (three) a(k + 2, k - 1) = 0;
      }
      for (int c = k > l ? k : l; c <= hi; ++c) {
        double t = v0 * a(k, c) + v1 * a(k + 1, c);
        if (three) t += v2 * a(k + 2, c);
        t *= beta;
        a(k, c) -= t * v0, a(k + 1, c) -= t * v1;
        if (three) a(k + 2, c) -= t * v2;
      }
      for (int r = l; r <= std::min(k + 3, hi); ++r) {
        double t = a(r, k) * v0 + a(r, k + 1) * v1;
        if (three) t += a(r, k + 2) * v2;
        t *= beta;
        a(r, k) -= t * v0, a(r, k + 1) -= t * v1;
        if (three) a(r, k + 2) -= t * v2;
      }
    }
  }
  return true;
}

void HessenbergLU::compute(const Eigen::MatrixXd& H, int k, std::complex<double> shift) {
  U = H.topLeftCorner(k, k).cast<std::complex<double>>();
  U.diagonal().array() -= shift;
  lower.assign(k, 0);
  swapped.assign(k, 0);
  for (int j = 0; j + 1 < k; ++j) {
    if (std::abs(U(j + 1, j)) > std::abs(U(j, j))) {  // partial pivoting between the two rows
      for (int c = j; c < k; ++c) std::swap(U(j, c), U(j + 1, c));
      swapped[j] = 1;
    }
    if (U(j, j) == 0.0) continue;
    lower[j] = U(j + 1, j) / U(j, j);
    for (int c = j; c < k; ++c) U(j + 1, c) -= lower[j] * U(j, c);
  }
}

void HessenbergLU::solve(Eigen::VectorXcd& y) const {
  const int k = int(U.rows());
  for (int j = 0; j + 1 < k; ++j) {
    if (swapped[j]) std::swap(y[j], y[j + 1]);
    y[j + 1] -= lower[j] * y[j];
  }
  for (int i = k - 1; i >= 0; --i) {
    std::complex<double> v = y[i];
    for (int c = i + 1; c < k; ++c) v -= U(i, c) * y[c];
    const std::complex<double> pivot = U(i, i) == 0.0 ? std::complex<double>(1e-300) : U(i, i);
    y[i] = v / pivot;
  }
}

LinearCuttingSystem state_space(const ModalDynamics& modes) {
  LinearCuttingSystem s;
  // The modes that move the tool in the cutting plane; one along z alone does not take part.
  std::vector<DirectedMode> in_plane;
  bool along[2] = {false, false};
  for (const DirectedMode& m : modes.all()) {
    if (m.direction.head<2>().isZero(0.0)) continue;
    in_plane.push_back(m);
    for (int k = 0; k < 2; ++k) along[k] = along[k] || m.direction[k] != 0;
  }
  for (int k = 0; k < 2; ++k)
    if (along[k]) s.directions.push_back(k);
  const int n = int(in_plane.size()), p = int(s.directions.size());
  s.A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  s.B = Eigen::MatrixXd::Zero(2 * n, p);
  s.C = Eigen::MatrixXd::Zero(p, 2 * n);
  s.A.topRightCorner(n, n).setIdentity();
  for (int r = 0; r < n; ++r) {
    const Mode& m = in_plane[size_t(r)].mode;
    s.A(n + r, r) = -m.stiffness / m.mass;
    s.A(n + r, n + r) = -m.damping / m.mass;
    for (int row = 0; row < p; ++row) {  // modal force d . F, displacement d q
      const double d = in_plane[size_t(r)].direction[s.directions[size_t(row)]];
      s.B(n + r, row) = d / m.mass;
      s.C(row, r) = d;
    }
  }
  return s;
}

LinearCuttingSystem cutting_system(const StabilityProblem& p) {
  return p.system.empty() ? state_space(p.modes) : p.system;
}

DelayMapStability::DelayMapStability(const StabilityProblem& p, int intervals)
    : problem_(p), sys_(cutting_system(p)), m_(intervals) {
  if (intervals < 2) throw UserError("stability: the tooth period needs at least 2 intervals");
  if (p.teeth < 1) throw UserError("stability: the tool needs teeth");
  d_ = sys_.states();
  if (d_ == 0) throw UserError("stability: the tool has no modes");
  p_ = int(sys_.directions.size());
  if (p_ < 1 || p_ > 2 || sys_.A.cols() != d_ || sys_.B.rows() != d_ || sys_.B.cols() != p_ ||
      sys_.C.rows() != p_ || sys_.C.cols() != d_)
    throw UserError("stability: the cutting system's A, B, C and directions do not fit together");
  D_ = d_ + p_ * m_;
  P_.assign(m_, Eigen::MatrixXd(d_, d_));
  Q0_.assign(m_, Eigen::MatrixXd(d_, p_));
  Q1_.assign(m_, Eigen::MatrixXd(d_, p_));
  z_.resize(D_), w_.resize(D_);
}

void DelayMapStability::restrict(const Eigen::Matrix2d& K, Eigen::MatrixXd& out) const {
  out.resize(p_, p_);
  for (int r = 0; r < p_; ++r)
    for (int c = 0; c < p_; ++c) out(r, c) = K(sys_.directions[r], sys_.directions[c]);
}

namespace {
// One tooth period of the map, for d states and p directions known at compile time (FixedD,
// FixedP > 0: the 1-DOF and the two-direction modal tools, loops the compiler unrolls) or at run
// time (0). in = [y_0; X_{-1}; ...; X_{-m}], out = [y_m; X_{m-1}; ...; X_0]: the history is read
// and written in place by index instead of being shifted each interval. Plain loops: d and p are a
// few states, where Eigen's dynamic-size products cost more in set-up than in arithmetic.
template <int FixedD, int FixedP>
void apply_period(int m, int d_run, int p_run, const double* Cm, const std::vector<Eigen::MatrixXd>& Ps,
                  const std::vector<Eigen::MatrixXd>& Q0s, const std::vector<Eigen::MatrixXd>& Q1s,
                  const double* in, double* out, double* y, double* next) {
  const int d = FixedD > 0 ? FixedD : d_run, p = FixedP > 0 ? FixedP : p_run;
  const double* history = in + d;  // X_{-j} at history + (j - 1) p
  double* written = out + d;       // X_i at written + (m - 1 - i) p
  for (int r = 0; r < d; ++r) y[r] = in[r];
  for (int i = 0; i < m; ++i) {
    double* Xi = written + (m - 1 - i) * p;
    for (int r = 0; r < p; ++r) {
      double x = 0;
      for (int c = 0; c < d; ++c) x += Cm[r + c * p] * y[c];
      Xi[r] = x;
    }
    const double* oldest = history + (m - 1 - i) * p;                                     // X_{i-m}
    const double* newer = i + 1 < m ? history + (m - 2 - i) * p : written + (m - 1) * p;  // X_{i+1-m}
    const double *P = Ps[i].data(), *Q0 = Q0s[i].data(), *Q1 = Q1s[i].data();
    for (int r = 0; r < d; ++r) {
      double v = 0;
      for (int c = 0; c < d; ++c) v += P[r + c * d] * y[c];
      for (int c = 0; c < p; ++c) v += Q0[r + c * d] * oldest[c] + Q1[r + c * d] * newer[c];
      next[r] = v;
    }
    std::swap(y, next);
  }
  for (int r = 0; r < d; ++r) out[r] = y[r];
}
}  // namespace

void DelayMapStability::apply_monodromy(const double* in, double* out) {
  const double* C = sys_.C.data();
  double *y = z_.data(), *next = w_.data();
  if (d_ == 2 && p_ == 1)
    apply_period<2, 1>(m_, d_, p_, C, P_, Q0_, Q1_, in, out, y, next);
  else if (d_ == 4 && p_ == 2)
    apply_period<4, 2>(m_, d_, p_, C, P_, Q0_, Q1_, in, out, y, next);
  else
    apply_period<0, 0>(m_, d_, p_, C, P_, Q0_, Q1_, in, out, y, next);
}

Eigen::MatrixXd DelayMapStability::monodromy(double depth) {
  set_depth(depth);
  Eigen::MatrixXd phi(D_, D_);
  Eigen::VectorXd e(D_), col(D_);
  for (int j = 0; j < D_; ++j) {
    e.setZero();
    e[j] = 1;
    apply_monodromy(e.data(), col.data());
    phi.col(j) = col;
  }
  return phi;
}

std::complex<double> DelayMapStability::dominant_multiplier(double depth) {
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
  Eigen::VectorXd& w = arnoldi_w_;
  w.resize(D);
  while (true) {
    for (int j = built; j < k; ++j) {
      apply_monodromy(V_.col(j).data(), w.data());  // a column of V_ is contiguous
      for (int pass = 0; pass < 2; ++pass) {  // classical Gram-Schmidt, twice, as two products
        gram_.noalias() = V_.leftCols(j + 1).transpose() * w;
        H_.col(j).head(j + 1) += gram_;
        w.noalias() -= V_.leftCols(j + 1) * gram_;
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
    // Eigenvalues only, by a Francis QR on the window that is still coupled (H is already upper
    // Hessenberg), then the dominant Ritz vector by two steps of inverse iteration on H - mu I,
    // for the residual |h_{k+1,k}| |y_k| / |y|.
    hessenberg_ = H_.topLeftCorner(k, k);
    ritz_values_.resize(k);
    if (!hessenberg_eigenvalues(hessenberg_.data(), k, k, ritz_values_.data())) {
      hessenberg_ = H_.topLeftCorner(k, k);  // no convergence: Eigen's eigensolver decides
      ritz_values_ = Eigen::EigenSolver<Eigen::MatrixXd>(hessenberg_, false).eigenvalues();
    }
    for (int i = 0; i < k; ++i)
      if (i == 0 || std::norm(ritz_values_[i]) > std::norm(best)) best = ritz_values_[i];
    ritz_lu_.compute(H_, k, best * (1 + 1e-13));  // off the eigenvalue by round-off only
    Eigen::VectorXcd& y = ritz_vector_;
    y.setOnes(k);
    for (int step = 0; step < 2; ++step) {
      ritz_lu_.solve(y);
      y /= y.norm();
    }
    double residual = std::abs(H_(k, k - 1)) * std::abs(y[k - 1]);
    if (k >= D || k >= 64 || residual <= 1e-10 * std::max(std::abs(best), 1e-3)) break;
    k = std::min({D, 64, k + 8});
  }
  return best;
}

double critical_depth(DelayMapStability& ws, double depth_max, double tolerance, bool* flip) {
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

Eigen::MatrixXd lobes_grid(const StabilityProblem& p, DiscretizationMethod method, int intervals,
                           const std::vector<double>& speeds, const std::vector<double>& depths,
                           int threads, Eigen::MatrixXi* flip) {
  Eigen::MatrixXd radius(speeds.size(), depths.size());
  if (flip) flip->setZero(speeds.size(), depths.size());
  threads = std::max(1, threads);
  auto make = [&]() -> std::unique_ptr<DelayMapStability> {
    if (method == DiscretizationMethod::full) return std::make_unique<FdmWorkspace>(p, FdmSettings{intervals});
    return std::make_unique<SdmWorkspace>(p, SdmSettings{intervals});
  };
  make();  // a bad problem throws here, not inside a thread
  auto work = [&](int t) {
    const auto ws = make();
    for (size_t i = t; i < speeds.size(); i += threads) {
      ws->set_speed(speeds[i]);
      for (size_t j = 0; j < depths.size(); ++j) {
        auto mu = ws->dominant_multiplier(depths[j]);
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
