#include "milling/modal_fit.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <random>

#include "milling/case_file.hpp"

using namespace robomill::milling;

namespace {
// Gaussian samples from the standard mt19937_64 sequence by Box-Muller (portable: the standard
// library's distributions are not the same on every implementation).
struct Noise {
  std::mt19937_64 engine{2026};
  double uniform() { return (double(engine() >> 11) + 0.5) * 0x1.0p-53; }
  double gaussian() { return std::sqrt(-2 * std::log(uniform())) * std::cos(2 * M_PI * uniform()); }
};

// The receptance of `md` on `freqs` (Hz) with complex Gaussian noise of `noise` x each entry's peak.
MeasuredFrf synthesize(const ModalDynamics& md, int axes, const std::vector<double>& freqs, double noise) {
  MeasuredFrf frf;
  frf.file = "synthesized";
  frf.axes = axes;
  Eigen::Matrix3d peak = Eigen::Matrix3d::Zero();
  for (double f : freqs) {
    frf.frequency_hz.push_back(f);
    frf.H.push_back(md.receptance(2 * M_PI * f));
    peak = peak.cwiseMax(frf.H.back().cwiseAbs());
  }
  Noise n;
  for (auto& H : frf.H)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) H(r, c) += noise * peak(r, c) / std::sqrt(2.0) * std::complex<double>(n.gaussian(), n.gaussian());
  if (axes == 2)
    for (auto& H : frf.H) H.row(2).setZero(), H.col(2).setZero();
  return frf;
}

// The fitted set against the true one: every true mode has a fitted one within the bounds.
void check_fit(const ModalFit& fit, const ModalDynamics& truth, int axes, double df, double dzeta, double angle_deg) {
  REQUIRE(fit.modes.size() == truth.directed.size());
  for (size_t i = 0; i < truth.directed.size(); ++i) {
    const DirectedMode& t = truth.directed[i];
    const double f = t.mode.natural_frequency() / (2 * M_PI);
    const double zeta = t.mode.damping / (2 * t.mode.mass * t.mode.natural_frequency());
    Eigen::Vector3d d = t.direction;
    if (axes == 2) d.z() = 0, d.normalize();
    const FittedMode& m = fit.modes[i];  // both by frequency
    const double angle = std::acos(std::min(1.0, std::abs(m.direction.dot(d)))) * 180 / M_PI;
    INFO("mode " << i + 1 << ": " << m.frequency_hz << " Hz (true " << f << "), zeta " << m.damping_ratio << " (true "
                 << zeta << "), direction off by " << angle << " deg, residue phase "
                 << std::arg(m.residue) * 180 / M_PI << " deg");
    CHECK(std::abs(m.frequency_hz / f - 1) < df);
    CHECK(std::abs(m.damping_ratio / zeta - 1) < dzeta);
    CHECK(angle < angle_deg);
    CHECK(residue_phase_error(m.residue) < max_residue_phase_error);  // a real mode, usable by every method
  }
}

// rms |H_fit - H_true| / rms |H_true| over the band: the fit against the noise-free FRF.
double error_to_truth(const ModalFit& fit, const ModalDynamics& truth, int axes, double lo, double hi) {
  const ModalDynamics fitted = fitted_dynamics(fit);
  double num = 0, den = 0;
  for (double f = lo; f <= hi; f += 0.5) {
    const Eigen::Matrix3cd A = fitted.receptance(2 * M_PI * f), B = truth.receptance(2 * M_PI * f);
    num += (A - B).topLeftCorner(axes, axes).squaredNorm(), den += B.topLeftCorner(axes, axes).squaredNorm();
  }
  return std::sqrt(num / den);
}
}  // namespace

TEST_CASE("fit-modes recovers the shipped synthesized robot tool point (3 x 3, close modes, 1 % noise)",
          "[milling][modal-fit]") {
  // Reference: the modal set the shipped FRF was synthesized from (cases/machine/tool_point_modes.toml,
  // tools/synthesize_frf.py, numpy's generator): 17.0 and 18.2 Hz (half-power bands of 1.4 and 1.8 Hz,
  // 1.2 Hz apart), 42 and 210 Hz, 3-D directions, noise of 1 % of each entry's peak.
  const std::string dir = std::string(ROBOMILL_SOURCE_DIR) + "/cases/machine/";
  const MillingCase c = read_milling_case(dir + "tool_point_modes.toml");
  const MeasuredFrf frf = read_frf_csv(dir + "tool_point_frf.csv");
  REQUIRE(frf.axes == 3);
  ModalFitSettings s;
  s.modes = 4;
  const ModalFit fit = fit_modes(frf, s);
  INFO("fit error " << fit.fit_error << ", full matrices " << fit.full_matrix_error << ", order " << fit.order);
  // frequencies within 0.1 %, damping ratios within 2 %, directions within 1 degree
  check_fit(fit, c.modes, 3, 0.001, 0.02, 1.0);
  CHECK(error_to_truth(fit, c.modes, 3, 5, 300) < 0.01);  // the fitted FRF is closer to the truth than the noise
  // the fit's error is the noise: the data's rms distance from the true FRF, relative to the data's rms
  double noise = 0, data = 0;
  for (size_t k = 0; k < frf.frequency_hz.size(); ++k) {
    noise += (frf.H[k] - c.modes.receptance(2 * M_PI * frf.frequency_hz[k])).squaredNorm();
    data += frf.H[k].squaredNorm();
  }
  noise = std::sqrt(noise / data);
  INFO("noise " << noise);
  CHECK(fit.fit_error > 0.97 * noise);
  CHECK(fit.fit_error < 1.01 * noise);
}

TEST_CASE("fit-modes separates two overlapping modes in an x, y FRF with 1 % noise in a band", "[milling][modal-fit]") {
  // Reference: the modal set the FRF is synthesized from: 800 and 830 Hz (half-power bands of 32
  // and 33 Hz: the peaks merge), nearly orthogonal in-plane directions, and a third mode at 1900 Hz
  // beyond the band fitted (500-1300 Hz), whose tail the two fitted modes absorb.
  ModalDynamics truth;
  truth.directed.push_back({mode_from_modal(800, 0.02, 3e7), Eigen::Vector3d(0.9, 0.3, 0.3).normalized()});
  truth.directed.push_back({mode_from_modal(830, 0.02, 4e7), Eigen::Vector3d(-0.3, 0.95, 0.1).normalized()});
  truth.directed.push_back({mode_from_modal(1900, 0.03, 9e7), Eigen::Vector3d(0.6, 0.8, 0).normalized()});
  std::vector<double> freqs;
  for (double f = 300; f <= 2500; f += 1) freqs.push_back(f);
  const MeasuredFrf frf = synthesize(truth, 2, freqs, 0.01);
  ModalFitSettings s;
  s.modes = 2;
  s.band_lo_hz = 500, s.band_hi_hz = 1300;
  const ModalFit fit = fit_modes(frf, s);
  INFO("fit error " << fit.fit_error << ", order " << fit.order);
  ModalDynamics in_band = truth;
  in_band.directed.pop_back();
  check_fit(fit, in_band, 2, 0.001, 0.02, 1.0);
  CHECK(error_to_truth(fit, in_band, 2, 500, 1300) < 0.01);  // the in-band modes, without the tail
}

TEST_CASE("MODES.toml read back as a case gives the fitted receptance", "[milling][modal-fit]") {
  // Reference: the fit's own receptance; the file's numbers (9 significant digits) carry it.
  ModalDynamics truth;
  truth.directed.push_back({mode_from_modal(500, 0.03, 2e7), Eigen::Vector3d(1, 0.2, 0).normalized()});
  std::vector<double> freqs;
  for (double f = 200; f <= 900; f += 2) freqs.push_back(f);
  ModalFitSettings s;
  s.modes = 1;
  const ModalFit fit = fit_modes(synthesize(truth, 2, freqs, 0.0), s);
  CHECK(fit.fit_error < 1e-6);  // noise-free: exact
  const std::string text = modes_toml(fit, "synthesized.csv") +
                           "[tool]\ndiameter = 0.01\nteeth = 2\n[cutting]\nKtc = 6e8\nKrc = 2e8\n[cut]\nradial_depth = 0.005\n";
  const std::string path = "modal_fit_test_case.toml";
  { std::ofstream(path) << text; }
  const MillingCase c = read_milling_case(path);
  std::remove(path.c_str());
  REQUIRE(c.modes.directed.size() == 1);
  const ModalDynamics fitted = fitted_dynamics(fit);
  for (double f : {300.0, 500.0, 700.0}) {
    INFO(f << " Hz: " << (c.modes.receptance(2 * M_PI * f) - fitted.receptance(2 * M_PI * f)).norm() << " of "
                << fitted.receptance(2 * M_PI * f).norm());
    CHECK((c.modes.receptance(2 * M_PI * f) - fitted.receptance(2 * M_PI * f)).norm() <
          1e-7 * fitted.receptance(2 * M_PI * f).norm());
  }
  CHECK(c.modes.directed[0].mode.stiffness == Approx(2e7).epsilon(1e-6));  // the real mode of the residue
}
