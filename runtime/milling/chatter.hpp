#pragma once
// Chatter detection from a time-domain milling run: once-per-tooth-period (Poincare) sampling of
// the tool displacement (Honeycutt & Schmitz, J. Manuf. Sci. Eng. 138 (2016)): a stable cut is
// periodic, so the samples converge to one point; secondary Hopf chatter spreads them over an
// ellipse; period doubling alternates between two points. A spectrum check away from the
// tooth-passing harmonics gives a second opinion.
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace robomill::milling {

struct ChatterSettings {
  double settle_fraction = 0.4;  // samples before this fraction of the run are ignored
  double level_min = 1e-3;  // metric below this: converged (stable) whatever the trend; the
                            // chord noise of the surface keeps a floor near 1e-4
  double flip_ratio = 0.3;       // |X_k - X_k-2| / |X_k - X_k-1| below this: period doubling
  double spectrum_threshold = 0.2;  // non-harmonic share of the spectrum above this: chatter
};

struct ChatterVerdict {
  bool chatter = false;
  std::string kind = "stable";  // stable, hopf or flip
  double metric = 0;            // mean |X_k - X_k-1| over the late samples / RMS displacement
  double growth = 0;  // fitted growth of ln |X_k - X_k-1| over the window (> 0: growing)
  double period_two = 1;        // mean |X_k - X_k-2| / mean |X_k - X_k-1|, late samples
  double nonharmonic = 0;       // share of the displacement spectrum off tooth-passing harmonics
};

// `samples`: displacement once per tooth period; `signal`: displacement (one component or a
// norm) at every step over whole tooth periods, `steps_per_period` per period (may be empty).
ChatterVerdict assess_chatter(const std::vector<Eigen::Vector2d>& samples,
                              const std::vector<double>& signal, int steps_per_period,
                              const ChatterSettings& settings = {});

// Share of the spectrum's energy (DC excluded) not at multiples of the tooth-passing frequency,
// over the last whole tooth periods of `signal`.
double nonharmonic_fraction(const std::vector<double>& signal, int steps_per_period);

}  // namespace robomill::milling
