#include "milling/modal_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "core/error.hpp"

namespace robomill::milling {
namespace {
using cd = std::complex<double>;

// The band's data: K frequencies x E measured entries (row-major entry index 3 r + c), scaled by
// one factor so that the normal equations are of order one.
struct BandData {
  std::vector<double> w;           // rad/s
  Eigen::MatrixXcd H;              // K x E, scaled
  std::vector<int> entries;        // 3 r + c of each column
  double scale = 1;                // H_scaled = H / scale
  int axes = 2;
};

struct Pole {
  double wn = 0, zeta = 0;
  cd lambda() const { return {-zeta * wn, wn * std::sqrt(1 - zeta * zeta)}; }
};

// LSCF (real coefficients, z = exp(i w dt), dt = 1 / (2 f_max)): poles of the order-n common
// denominator, those that are physical in the band.
std::vector<Pole> lscf_poles(const BandData& b, int n) {
  const int K = int(b.w.size()), E = int(b.entries.size());
  const double dt = M_PI / b.w.back();
  Eigen::MatrixXcd X(K, n + 1);
  for (int k = 0; k < K; ++k)
    for (int j = 0; j <= n; ++j) X(k, j) = std::polar(1.0, b.w[size_t(k)] * dt * j);
  const Eigen::MatrixXd R = (X.adjoint() * X).real();
  const Eigen::LDLT<Eigen::MatrixXd> Rinv(R);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 1, n + 1);
  for (int e = 0; e < E; ++e) {
    const Eigen::MatrixXcd Y = -(b.H.col(e).asDiagonal() * X);
    const Eigen::MatrixXd S = (X.adjoint() * Y).real(), T = (Y.adjoint() * Y).real();
    M += T - S.transpose() * Rinv.solve(S);
  }
  // a_n = 1: the rest from the first n normal equations
  const Eigen::VectorXd a = M.topLeftCorner(n, n).ldlt().solve(-M.topRightCorner(n, 1));
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) companion(0, j) = -a[n - 1 - j];
  for (int j = 1; j < n; ++j) companion(j, j - 1) = 1;
  const Eigen::VectorXcd z = companion.eigenvalues();
  std::vector<Pole> out;
  for (int i = 0; i < n; ++i) {
    const cd s = std::log(z[i]) / dt;
    if (!(s.imag() > 0)) continue;
    Pole p{std::abs(s), -s.real() / std::abs(s)};
    if (p.zeta > 0 && p.zeta < 0.5 && p.wn >= b.w.front() && p.wn <= b.w.back()) out.push_back(p);
  }
  return out;
}

// LSFD: every entry's residues for fixed poles, in the least-squares sense over the band, with a
// real upper and lower residual per entry (R_u - R_l / w^2: the modes above and below the band,
// which would otherwise bend the residues of those in it; they are not part of the modal set). The
// residual's norm squared. `residues` gets (poles x entries), `tails` (may be null) the FRF of the
// two residual terms (K x E).
double lsfd(const BandData& b, const std::vector<Pole>& poles, Eigen::MatrixXcd* residues,
            Eigen::MatrixXcd* tails = nullptr) {
  const int K = int(b.w.size()), E = int(b.entries.size()), P = int(poles.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * K, 2 * P + 2), B(2 * K, E);
  for (int k = 0; k < K; ++k) A(k, 2 * P) = 1, A(k, 2 * P + 1) = -1 / (b.w[size_t(k)] * b.w[size_t(k)]);
  for (int r = 0; r < P; ++r) {
    const cd l = poles[size_t(r)].lambda();
    for (int k = 0; k < K; ++k) {
      const cd s(0, b.w[size_t(k)]), g1 = 1.0 / (s - l), g2 = 1.0 / (s - std::conj(l));
      const cd ga = g1 + g2, gb = cd(0, 1) * (g1 - g2);  // R = a + i b
      A(k, 2 * r) = ga.real(), A(K + k, 2 * r) = ga.imag();
      A(k, 2 * r + 1) = gb.real(), A(K + k, 2 * r + 1) = gb.imag();
    }
  }
  for (int e = 0; e < E; ++e) B.col(e) << b.H.col(e).real(), b.H.col(e).imag();
  const Eigen::VectorXd norms = A.colwise().norm().transpose();
  const Eigen::MatrixXd As = A * norms.cwiseInverse().asDiagonal();
  Eigen::MatrixXd x = As.colPivHouseholderQr().solve(B);
  x = norms.cwiseInverse().asDiagonal() * x;
  if (residues) {
    residues->resize(P, E);
    for (int r = 0; r < P; ++r)
      for (int e = 0; e < E; ++e) (*residues)(r, e) = cd(x(2 * r, e), x(2 * r + 1, e));
  }
  if (tails) {
    tails->resize(K, E);
    for (int k = 0; k < K; ++k)
      for (int e = 0; e < E; ++e) (*tails)(k, e) = A(k, 2 * P) * x(2 * P, e) + A(k, 2 * P + 1) * x(2 * P + 1, e);
  }
  return (A * x - B).squaredNorm();
}

// Levenberg-Marquardt on (ln wn, ln zeta) of every pole, the residues solved at each trial
// (variable projection), the Jacobian by central differences.
void refine(const BandData& b, std::vector<Pole>& poles) {
  const int P = int(poles.size()), n = 2 * P;
  auto pack = [&](const std::vector<Pole>& ps) {
    Eigen::VectorXd x(n);
    for (int r = 0; r < P; ++r) x[2 * r] = std::log(ps[size_t(r)].wn), x[2 * r + 1] = std::log(ps[size_t(r)].zeta);
    return x;
  };
  auto unpack = [&](const Eigen::VectorXd& x) {
    std::vector<Pole> ps(static_cast<size_t>(P));
    for (int r = 0; r < P; ++r) ps[size_t(r)] = {std::exp(x[2 * r]), std::min(0.9, std::exp(x[2 * r + 1]))};
    return ps;
  };
  // the residual vector itself, for the Jacobian
  auto residual = [&](const Eigen::VectorXd& x) {
    const std::vector<Pole> ps = unpack(x);
    Eigen::MatrixXcd R, tails;
    lsfd(b, ps, &R, &tails);
    const int K = int(b.w.size()), E = int(b.entries.size());
    Eigen::VectorXd out(2 * K * E);
    for (int k = 0; k < K; ++k) {
      const cd s(0, b.w[size_t(k)]);
      for (int e = 0; e < E; ++e) {
        cd h = tails(k, e);
        for (int r = 0; r < P; ++r) {
          const cd l = ps[size_t(r)].lambda();
          h += R(r, e) / (s - l) + std::conj(R(r, e)) / (s - std::conj(l));
        }
        const cd d = h - b.H(k, e);
        out[2 * (k * E + e)] = d.real(), out[2 * (k * E + e) + 1] = d.imag();
      }
    }
    return out;
  };
  Eigen::VectorXd x = pack(poles), r = residual(x);
  double cost = r.squaredNorm(), mu = 1e-3;
  for (int iteration = 0; iteration < 60; ++iteration) {
    Eigen::MatrixXd J(r.size(), n);
    for (int j = 0; j < n; ++j) {
      const double h = 1e-6;
      Eigen::VectorXd xp = x, xm = x;
      xp[j] += h, xm[j] -= h;
      J.col(j) = (residual(xp) - residual(xm)) / (2 * h);
    }
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 12 && !improved; ++tries) {
      Eigen::MatrixXd Aug = JtJ;
      Aug.diagonal() += mu * JtJ.diagonal().cwiseMax(1e-12 * JtJ.diagonal().maxCoeff());
      const Eigen::VectorXd step = Aug.ldlt().solve(-g);
      const Eigen::VectorXd xn = x + step, rn = residual(xn);
      const double cn = rn.squaredNorm();
      if (std::isfinite(cn) && cn < cost) {
        const double gain = (cost - cn) / cost;
        x = xn, r = rn, cost = cn, mu = std::max(mu / 3, 1e-12), improved = true;
        if (gain < 1e-12) iteration = 1000;
      } else {
        mu *= 4;
      }
    }
    if (!improved) break;
  }
  poles = unpack(x);
}

// rho d d^T closest to a symmetric residue matrix (entries row-major over `axes`), d real unit.
void rank_one(const Eigen::MatrixXcd& Rm, FittedMode& mode) {
  const Eigen::MatrixXcd S = 0.5 * (Rm + Rm.transpose());
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(S, Eigen::ComputeFullU);
  const Eigen::VectorXcd u = svd.matrixU().col(0);
  const double alpha = 0.5 * std::arg(u.cwiseProduct(u).sum());  // u = d e^{i alpha} for a real mode
  Eigen::VectorXd d = (u * std::polar(1.0, -alpha)).real();
  d.normalize();
  Eigen::Index big;
  d.cwiseAbs().maxCoeff(&big);
  if (d[big] < 0) d = -d;
  const cd rho = (d.transpose().cast<cd>() * S * d.cast<cd>())(0, 0);
  mode.direction = Eigen::Vector3d::Zero();
  mode.direction.head(d.size()) = d;
  mode.residue = rho;
  mode.rank1_error = (Rm - rho * (d * d.transpose()).cast<cd>()).norm() / Rm.norm();
}

// rms error of a modal receptance against the band's (scaled) data, relative to the data's rms.
double relative_error(const BandData& b, const ModalDynamics& md) {
  double num = 0, den = 0;
  for (size_t k = 0; k < b.w.size(); ++k) {
    const Eigen::Matrix3cd G = md.receptance(b.w[k]) / b.scale;
    for (size_t e = 0; e < b.entries.size(); ++e) {
      const int i = b.entries[e];
      num += std::norm(G(i / 3, i % 3) - b.H(Eigen::Index(k), Eigen::Index(e)));
      den += std::norm(b.H(Eigen::Index(k), Eigen::Index(e)));
    }
  }
  return std::sqrt(num / den);
}

}  // namespace

ModalFit fit_modes(const MeasuredFrf& frf, const ModalFitSettings& s) {
  if (s.modes < 1 || s.modes > 20) throw UserError("--modes must be from 1 to 20");
  const double lo = s.band_lo_hz > 0 ? s.band_lo_hz : frf.frequency_hz.front();
  const double hi = s.band_hi_hz > 0 ? s.band_hi_hz : frf.frequency_hz.back();
  if (!(hi > lo)) throw UserError("--band A:B needs 0 < A < B (Hz)");
  BandData b;
  b.axes = frf.axes;
  for (int r = 0; r < frf.axes; ++r)
    for (int c = 0; c < frf.axes; ++c) b.entries.push_back(3 * r + c);
  std::vector<size_t> rows;
  for (size_t k = 0; k < frf.frequency_hz.size(); ++k)
    if (frf.frequency_hz[k] >= lo && frf.frequency_hz[k] <= hi) rows.push_back(k);
  if (rows.size() < size_t(8 * s.modes)) {
    char text[300];
    std::snprintf(text, sizeof text, "%s: the band %.6g to %.6g Hz holds %zu frequencies, fewer than 8 per mode (%d)",
                  frf.file.c_str(), lo, hi, rows.size(), 8 * s.modes);
    throw UserError(text);
  }
  b.H.resize(Eigen::Index(rows.size()), Eigen::Index(b.entries.size()));
  double sum = 0;
  for (size_t k = 0; k < rows.size(); ++k) {
    b.w.push_back(2 * M_PI * frf.frequency_hz[rows[k]]);
    for (size_t e = 0; e < b.entries.size(); ++e) {
      const int i = b.entries[e];
      b.H(Eigen::Index(k), Eigen::Index(e)) = frf.H[rows[k]](i / 3, i % 3);
      sum += std::norm(frf.H[rows[k]](i / 3, i % 3));
    }
  }
  b.scale = std::sqrt(sum / double(b.H.size()));
  if (!(b.scale > 0)) throw UserError(frf.file + ": the FRF is zero over the band");
  b.H /= b.scale;

  ModalFit best;
  best.fit_error = std::numeric_limits<double>::infinity();
  for (int n = 2 * s.modes; n <= 2 * s.modes + s.extra_orders; n += 2) {
    std::vector<Pole> poles = lscf_poles(b, n);
    if (int(poles.size()) < s.modes) continue;
    // keep the N poles of largest peak, |R| / (zeta wn), among the physical ones
    Eigen::MatrixXcd R;
    lsfd(b, poles, &R);
    std::vector<std::pair<double, Pole>> ranked;
    for (size_t r = 0; r < poles.size(); ++r)
      ranked.push_back({R.row(Eigen::Index(r)).norm() / (poles[r].zeta * poles[r].wn), poles[r]});
    std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& c) { return a.first > c.first; });
    poles.clear();
    for (int r = 0; r < s.modes; ++r) poles.push_back(ranked[size_t(r)].second);
    refine(b, poles);
    std::sort(poles.begin(), poles.end(), [](const Pole& a, const Pole& c) { return a.wn < c.wn; });
    bool physical = true;
    for (const Pole& p : poles) physical = physical && p.zeta < 0.5 && p.wn >= b.w.front() && p.wn <= b.w.back();
    if (!physical) continue;
    Eigen::MatrixXcd tails;
    lsfd(b, poles, &R, &tails);
    ModalFit fit;
    fit.order = n;
    ModalDynamics full;  // the full residue matrices, as unit-direction sums for the error
    for (size_t r = 0; r < poles.size(); ++r) {
      Eigen::MatrixXcd Rm(b.axes, b.axes);
      for (size_t e = 0; e < b.entries.size(); ++e) Rm(b.entries[e] / 3, b.entries[e] % 3) = R(Eigen::Index(r), Eigen::Index(e)) * b.scale;
      FittedMode m;
      m.frequency_hz = poles[r].wn / (2 * M_PI);
      m.damping_ratio = poles[r].zeta;
      rank_one(Rm, m);
      fit.modes.push_back(m);
    }
    // rho again by least squares with the directions fixed: the written set's best residues
    {
      const int K = int(b.w.size()), E = int(b.entries.size()), P = int(poles.size());
      Eigen::MatrixXd A(2 * K * E, 2 * P);
      Eigen::VectorXd y(2 * K * E);
      for (int k = 0; k < K; ++k)
        for (int e = 0; e < E; ++e) {
          const int i = b.entries[size_t(e)], row = 2 * (k * E + e);
          const cd target = b.H(k, e) - tails(k, e);  // the modes' part of the FRF
          y[row] = target.real(), y[row + 1] = target.imag();
          for (int r = 0; r < P; ++r) {
            const Eigen::Vector3d& d = fit.modes[size_t(r)].direction;
            const cd l = poles[size_t(r)].lambda(), sk(0, b.w[size_t(k)]);
            const cd g1 = 1.0 / (sk - l), g2 = 1.0 / (sk - std::conj(l));
            const cd ga = d[i / 3] * d[i % 3] * (g1 + g2), gb = d[i / 3] * d[i % 3] * cd(0, 1) * (g1 - g2);
            A(row, 2 * r) = ga.real(), A(row + 1, 2 * r) = ga.imag();
            A(row, 2 * r + 1) = gb.real(), A(row + 1, 2 * r + 1) = gb.imag();
          }
        }
      const Eigen::VectorXd x = A.colPivHouseholderQr().solve(y);
      for (int r = 0; r < P; ++r) fit.modes[size_t(r)].residue = cd(x[2 * r], x[2 * r + 1]) * b.scale;
    }
    fit.fit_error = relative_error(b, fitted_dynamics(fit));
    fit.fit_error_of_peak = fit.fit_error * std::sqrt(b.H.cwiseAbs2().mean()) / b.H.cwiseAbs().maxCoeff();
    {
      double num = 0, den = 0;
      for (int k = 0; k < int(b.w.size()); ++k) {
        const cd s(0, b.w[size_t(k)]);
        for (int e = 0; e < int(b.entries.size()); ++e) {
          cd h = tails(k, e);
          for (size_t r = 0; r < poles.size(); ++r) {
            const cd l = poles[r].lambda();
            h += R(Eigen::Index(r), e) / (s - l) + std::conj(R(Eigen::Index(r), e)) / (s - std::conj(l));
          }
          num += std::norm(h - b.H(k, e)), den += std::norm(b.H(k, e));
        }
      }
      fit.full_matrix_error = std::sqrt(num / den);
    }
    if (fit.fit_error < best.fit_error) best = fit;
  }
  if (best.modes.empty()) {
    char text[300];
    std::snprintf(text, sizeof text,
                  "%s: no model order from %d to %d gives %d physical modes (damping ratio below 0.5, frequency in "
                  "%.6g to %.6g Hz): fewer modes in the band, or a band around them",
                  frf.file.c_str(), 2 * s.modes, 2 * s.modes + s.extra_orders, s.modes, lo, hi);
    throw UserError(text);
  }
  best.points = int(b.w.size());
  best.band_lo_hz = lo, best.band_hi_hz = hi;
  return best;
}

ModalDynamics fitted_dynamics(const ModalFit& fit) {
  ModalDynamics md;
  for (const FittedMode& m : fit.modes) {
    DirectedMode d;
    d.direction = m.direction;
    d.residue = m.residue;
    // the receptance uses the residue; the mode carries the pole (and a mass from |R|)
    const double w = 2 * M_PI * m.frequency_hz, wd = w * std::sqrt(1 - m.damping_ratio * m.damping_ratio);
    d.mode = mode_from_mass(m.frequency_hz, m.damping_ratio, 1 / (2 * wd * std::max(std::abs(m.residue), 1e-300)));
    md.directed.push_back(d);
  }
  return md;
}

std::string modes_toml(const ModalFit& fit, const std::string& frf_file) {
  std::ostringstream o;
  char line[600];
  o << "# Fitted by robomill fit-modes from " << frf_file << "\n";
  std::snprintf(line, sizeof line,
                "# %d modes over %.6g to %.6g Hz (%d frequencies): LSCF poles (order %d), LSFD residues, poles refined by\n"
                "# Levenberg-Marquardt, residue matrices reduced to rank one.\n"
                "# fit error (rms over the band, relative to the FRF's rms): %.4g with these modes (%.4g of its peak), %.4g with\n# full residue matrices"
                 " and the upper and lower residual terms of the modes outside the band (not written here)\n",
                int(fit.modes.size()), fit.band_lo_hz, fit.band_hi_hz, fit.points, fit.order, fit.fit_error,
                fit.fit_error_of_peak, fit.full_matrix_error);
  o << line << "[dynamics]\nmodes = [\n";
  for (const FittedMode& m : fit.modes) {
    const double w = 2 * M_PI * m.frequency_hz, wd = w * std::sqrt(1 - m.damping_ratio * m.damping_ratio);
    std::snprintf(line, sizeof line,
                  "  { frequency = %.9g, damping_ratio = %.6g, residue = [%.9g, %.9g], direction = [%.9f, %.9f, %.9f] },"
                  "  # modal stiffness %.4g N/um, residue phase %.1f deg, rank-one error %.3g\n",
                  m.frequency_hz, m.damping_ratio, m.residue.real(), m.residue.imag(), m.direction.x(),
                  m.direction.y(), m.direction.z(), w * w / (2 * wd * std::abs(m.residue)) * 1e-6,
                  std::arg(m.residue) * 180 / M_PI, m.rank1_error);
    o << line;
  }
  o << "]\n";
  return o.str();
}

}  // namespace robomill::milling
