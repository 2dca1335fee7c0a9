// Zero-order approximation of the stability lobes (Altintas & Budak, CIRP Annals 44 (1995)).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.hpp"
#include "milling/lobes.hpp"

namespace robomill::milling {

Mode mode_from_modal(double frequency_hz, double damping_ratio, double stiffness) {
  if (!(frequency_hz > 0) || !(stiffness > 0) || damping_ratio < 0)
    throw UserError("a mode needs a positive frequency and stiffness and a damping ratio >= 0");
  Mode m;
  double w = 2 * M_PI * frequency_hz;
  m.stiffness = stiffness;
  m.mass = stiffness / (w * w);
  m.damping = 2 * damping_ratio * m.mass * w;
  return m;
}

Mode mode_from_mass(double frequency_hz, double damping_ratio, double mass) {
  if (!(frequency_hz > 0) || !(mass > 0) || damping_ratio < 0)
    throw UserError("a mode needs a positive frequency and mass and a damping ratio >= 0");
  double w = 2 * M_PI * frequency_hz;
  return mode_from_modal(frequency_hz, damping_ratio, mass * w * w);
}

Mode mode_from_residue(double frequency_hz, double damping_ratio, std::complex<double> residue) {
  if (!(frequency_hz > 0) || !(damping_ratio >= 0) || !(damping_ratio < 1))
    throw UserError("a residue mode needs a positive frequency and a damping ratio in [0, 1)");
  if (!std::isfinite(residue.real()) || !std::isfinite(residue.imag()) || std::abs(residue) == 0)
    throw UserError("the residue must be finite and not zero (m/N)");
  if (!(residue.imag() < 0)) {
    char text[300];
    std::snprintf(text, sizeof text,
                  "the residue [%.4g, %.4g] has a non-negative imaginary part: a real mode's is -1 / (2 m w_d), "
                  "negative for a positive modal mass (a sign flipped?)",
                  residue.real(), residue.imag());
    throw UserError(text);
  }
  const double wd = 2 * M_PI * frequency_hz * std::sqrt(1 - damping_ratio * damping_ratio);
  return mode_from_mass(frequency_hz, damping_ratio, 1 / (2 * wd * std::abs(residue)));
}

std::complex<double> DirectedMode::receptance(double w) const {
  using cd = std::complex<double>;
  if (residue == 0.0) return 1.0 / cd(mode.stiffness - mode.mass * w * w, mode.damping * w);
  const double wn = mode.natural_frequency(), zeta = mode.damping / (2 * mode.mass * wn);
  const cd lambda(-zeta * wn, wn * std::sqrt(1 - zeta * zeta)), s(0, w);
  return residue / (s - lambda) + std::conj(residue) / (s - std::conj(lambda));
}

std::vector<DirectedMode> ModalDynamics::all() const {
  std::vector<DirectedMode> out;
  out.reserve(size_t(size()));
  for (const Mode& m : x) out.push_back({m, Eigen::Vector3d::UnitX()});
  for (const Mode& m : y) out.push_back({m, Eigen::Vector3d::UnitY()});
  out.insert(out.end(), directed.begin(), directed.end());
  return out;
}

double ModalDynamics::max_natural_frequency() const {
  double w = 0;
  for (const DirectedMode& m : all()) w = std::max(w, m.mode.natural_frequency());
  return w;
}

double ModalDynamics::min_natural_frequency() const {
  double w = std::numeric_limits<double>::infinity();
  for (const DirectedMode& m : all()) w = std::min(w, m.mode.natural_frequency());
  return w;
}

Eigen::Matrix3cd ModalDynamics::receptance(double w) const {
  Eigen::Matrix3cd H = Eigen::Matrix3cd::Zero();
  for (const DirectedMode& m : all()) H += m.receptance(w) * (m.direction * m.direction.transpose()).cast<std::complex<double>>();
  return H;
}

void immersion_angles(double radial_depth, double diameter, bool up_milling, double& phi_start,
                      double& phi_exit) {
  if (!(radial_depth > 0) || radial_depth > diameter * (1 + 1e-12))
    throw UserError("radial depth must be in (0, diameter]");
  double r = std::min(radial_depth / diameter, 1.0);
  if (up_milling) {
    phi_start = 0;
    phi_exit = std::acos(1 - 2 * r);
  } else {
    phi_start = std::acos(2 * r - 1);
    phi_exit = M_PI;
  }
}

Eigen::Matrix2d mean_directional_factors(const StabilityProblem& p) {
  // Integrals over the immersion of the directional coefficients, times 2 (Altintas' [alpha]).
  const double Kr = p.Kn / p.Kt;
  auto prim = [&](double f) -> Eigen::Matrix2d {
    Eigen::Matrix2d a;
    a(0, 0) = std::cos(2 * f) - 2 * Kr * f + Kr * std::sin(2 * f);
    a(0, 1) = -std::sin(2 * f) - 2 * f + Kr * std::cos(2 * f);
    a(1, 0) = -std::sin(2 * f) + 2 * f + Kr * std::cos(2 * f);
    a(1, 1) = -std::cos(2 * f) - 2 * Kr * f - Kr * std::sin(2 * f);
    return 0.5 * a;
  };
  return prim(p.phi_exit) - prim(p.phi_start);
}

std::vector<double> zoa_critical_depth(const StabilityProblem& p, const std::vector<double>& speeds,
                                       const ZoaSettings& settings) {
  using cd = std::complex<double>;
  if (p.modes.size() == 0) throw UserError("stability: the tool has no modes");
  // the modes that move the tool in the cutting plane set the chatter frequencies scanned
  std::vector<DirectedMode> modes;
  double w_lo = std::numeric_limits<double>::infinity(), w_hi = 0;
  for (const DirectedMode& m : p.modes.all())
    if (!m.direction.head<2>().isZero(0.0)) {
      modes.push_back(m);
      w_lo = std::min(w_lo, 0.5 * m.mode.natural_frequency()), w_hi = std::max(w_hi, 3 * m.mode.natural_frequency());
    }
  if (modes.empty()) throw UserError("stability: no mode moves the tool in the cutting plane (x, y)");
  return zoa_critical_depth(p, speeds, w_lo, w_hi, [&](double w) {
    Eigen::Matrix2cd G = Eigen::Matrix2cd::Zero();
    for (const DirectedMode& m : modes) {
      const Eigen::Vector2d d = m.direction.head<2>();
      G += m.receptance(w) * (d * d.transpose()).cast<cd>();
    }
    return G;
  }, settings);
}

std::vector<double> zoa_critical_depth(const StabilityProblem& p, const std::vector<double>& speeds, double w_lo,
                                       double w_hi, const std::function<Eigen::Matrix2cd(double)>& receptance,
                                       const ZoaSettings& settings) {
  using cd = std::complex<double>;
  const Eigen::Matrix2d alpha = mean_directional_factors(p);
  if (!(w_lo > 0) || !(w_hi > w_lo)) throw UserError("stability: the chatter frequencies scanned must be a positive range");
  double speed_min = *std::min_element(speeds.begin(), speeds.end());
  if (!(speed_min > 0)) throw UserError("spindle speeds must be positive");
  // Enough lobes that the slowest lobe reaches below the slowest speed.
  const int lobes = int(std::ceil(w_hi * 2 * M_PI / (p.teeth * speed_min) / (2 * M_PI))) + 2;
  std::vector<double> best(speeds.size(), std::numeric_limits<double>::infinity());
  std::vector<size_t> order(speeds.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return speeds[a] < speeds[b]; });
  std::vector<double> sorted(speeds.size());
  for (size_t i = 0; i < order.size(); ++i) sorted[i] = speeds[order[i]];

  const int nw = settings.frequencies;
  // per frequency: the (up to two) eigenvalues of [alpha][G] giving a positive depth
  std::vector<std::array<double, 2>> depth(nw), eps(nw);
  std::vector<double> freq(nw);
  for (int i = 0; i < nw; ++i) {
    double w = w_lo * std::pow(w_hi / w_lo, double(i) / (nw - 1));
    freq[i] = w;
    const Eigen::Matrix2cd G = receptance(w);
    // eigenvalues of [alpha] [G] (G diagonal for modes along x and y alone)
    cd a = alpha(0, 0) * G(0, 0) + alpha(0, 1) * G(1, 0), b = alpha(0, 0) * G(0, 1) + alpha(0, 1) * G(1, 1);
    cd c = alpha(1, 0) * G(0, 0) + alpha(1, 1) * G(1, 0), d = alpha(1, 0) * G(0, 1) + alpha(1, 1) * G(1, 1);
    cd tr = a + d, det = a * d - b * c, disc = std::sqrt(tr * tr / 4.0 - det);
    cd mu[2] = {tr / 2.0 + disc, tr / 2.0 - disc};
    for (int e = 0; e < 2; ++e) {
      depth[i][e] = std::numeric_limits<double>::quiet_NaN();
      if (std::abs(mu[e]) < 1e-300) continue;
      cd inv = 1.0 / mu[e];
      if (!(inv.real() > 0)) continue;
      double kappa = inv.imag() / inv.real();
      depth[i][e] = 2 * M_PI / (p.teeth * p.Kt) * inv.real() * (1 + kappa * kappa);
      eps[i][e] = M_PI - 2 * std::atan(kappa);
    }
  }
  for (int k = 0; k < lobes; ++k)
    for (int e = 0; e < 2; ++e)
      for (int i = 0; i + 1 < nw; ++i) {
        if (std::isnan(depth[i][e]) || std::isnan(depth[i + 1][e])) continue;
        // spindle speed that puts the phase eps + 2 k pi in one tooth period
        double s0 = freq[i] * 2 * M_PI / (p.teeth * (eps[i][e] + 2 * M_PI * k));
        double s1 = freq[i + 1] * 2 * M_PI / (p.teeth * (eps[i + 1][e] + 2 * M_PI * k));
        double lo = std::min(s0, s1), hi = std::max(s0, s1);
        auto it = std::lower_bound(sorted.begin(), sorted.end(), lo);
        for (; it != sorted.end() && *it <= hi; ++it) {
          double f = hi > lo ? (*it - s0) / (s1 - s0) : 0.0;
          double a = depth[i][e] + f * (depth[i + 1][e] - depth[i][e]);
          size_t idx = order[it - sorted.begin()];
          best[idx] = std::min(best[idx], a);
        }
      }
  return best;
}

}  // namespace robomill::milling
