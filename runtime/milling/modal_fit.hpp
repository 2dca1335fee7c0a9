#pragma once
// A modal set fitted to a measured tool-point FRF (`robomill fit-modes`, docs/stability.md): the
// poles by the least-squares complex-frequency method (LSCF, the common-denominator estimator of
// PolyMAX: Guillaume, Verboven, Vanlanduit, Van der Auweraer & Peeters, IMAC XXI, 2003) at a
// range of model orders, the residues by least squares in the frequency domain (LSFD) with the
// poles fixed (with upper and lower residual terms for the modes outside the band), the poles then refined by Levenberg-Marquardt on the FRF error (the residues
// solved at each trial), and each mode's residue matrix reduced to rank one, rho d d^T with a
// real unit direction d (a real mode shape at the tool point).
#include <Eigen/Dense>
#include <complex>
#include <string>
#include <vector>

#include "milling/frf_file.hpp"
#include "milling/lobes.hpp"

namespace robomill::milling {

struct ModalFitSettings {
  int modes = 1;
  double band_lo_hz = 0, band_hi_hz = 0;  // both 0: the whole file
  int extra_orders = 12;                  // LSCF orders 2N, 2N + 2, ..., 2N + this are tried
};

struct FittedMode {
  double frequency_hz = 0, damping_ratio = 0;
  std::complex<double> residue;     // m/N: H = d d^T [R/(iw - lambda) + conj(R)/(iw - conj(lambda))]
  Eigen::Vector3d direction;        // unit; z = 0 when z was not measured
  double rank1_error = 0;           // ||R_matrix - R d d^T|| / ||R_matrix|| (Frobenius)
};

struct ModalFit {
  std::vector<FittedMode> modes;  // by frequency
  double fit_error = 0;           // rms |H_fit - H| / rms |H| over the band's measured entries
  double fit_error_of_peak = 0;   // rms |H_fit - H| / max |H| (the noise's scale on an impact test)
  double full_matrix_error = 0;   // the same with each mode's full residue matrix (before rank one)
                                  // and the upper and lower residual terms (not written)
  int order = 0;                  // the LSCF order that gave the poles kept
  int points = 0;                 // frequencies in the band
  double band_lo_hz = 0, band_hi_hz = 0;
};

// UserError for fewer than 4 points per mode in the band, a band outside the file's frequencies,
// or no order that gives `modes` physical poles (0 < damping ratio < 0.5, frequency in the band).
ModalFit fit_modes(const MeasuredFrf& frf, const ModalFitSettings& settings);

// The fitted set as directed residue modes (the same receptance).
ModalDynamics fitted_dynamics(const ModalFit& fit);

// MODES.toml: a [dynamics] modes list with the fit's provenance and errors in comments.
std::string modes_toml(const ModalFit& fit, const std::string& frf_file);

}  // namespace robomill::milling
