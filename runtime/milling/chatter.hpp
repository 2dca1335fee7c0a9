#pragma once
// Chatter detection from a time-domain milling run: once-per-tooth-period (Poincare) sampling of
// the tool displacement (Honeycutt & Schmitz, J. Manuf. Sci. Eng. 138 (2016)): a stable cut is
// periodic, so the samples converge to one point; secondary Hopf chatter spreads them over an
// ellipse; period doubling alternates between two points. The cutting force's spectrum away from
// the tooth-passing harmonics gives a second opinion (reported, not voted).
#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <vector>

namespace robomill::milling {

struct ChatterSettings {
  double settle_fraction = 0.4;  // samples before this fraction of the run are ignored
  double level_min = 1e-3;  // metric below this: converged (stable) whatever the trend; the
                            // chord noise of the surface keeps a floor near 1e-4
  double flip_ratio = 0.3;       // |X_k - X_k-2| / |X_k - X_k-1| below this: period doubling
  // Feed per tooth (m; 0: unknown). A once-per-period spread above saturation_spread times the
  // feed is chatter whatever the trend: the transient of a stable cut near its limit spreads the
  // samples by a few percent of the feed, and saturated chatter (the tool leaving the cut) stops
  // growing, so neither the trend nor the fitted multiplier sees it.
  double feed_per_tooth = 0;
  double saturation_spread = 0.5;
  // With a fitted |mu| > 1, the spread must also have grown by this much over the window
  // (ln of the ratio; 0 by default). A run whose samples are forced rather than free -- a robot's
  // controller stepping its voltages out of phase with the spindle -- fits |mu| near 1 either
  // side; real growth shows in the trend too.
  double min_window_growth = -1e300;
  // Samples per period of the motion the machine forces (1: the tooth period only). A robot's
  // controller holds its voltages for one sample period: with tooth and controller periods
  // commensurate (q tooth periods = p controller periods) the forced motion repeats every q
  // samples, and the once-per-tooth samples beat at multiples of 1/q cycles per sample. The
  // verdict then judges X_k - X_k-q, in which the forced motion cancels exactly and a free
  // (regenerative) vibration keeps its multiplier. forced_period_samples() finds q.
  int forced_period = 1;
  // Where the forcing is noisy (0: off; with feed_per_tooth > 0). A lightly damped mode driven by
  // broadband noise -- the surface's chords erring the chip by their sag, seen by a sampled
  // controller and folded into the robot's slow motion -- keeps a spread that wanders up and down
  // on the time scale of its damping, as long as a robot run's window; regenerative chatter grows
  // until the tool leaves the cut. Then, short of saturation, the verdict is chatter only where
  // the spread's growth over the window, continued for this many windows more, reaches the
  // saturation spread (saturation_spread x feed).
  double saturation_horizon = 0;
};

struct ChatterVerdict {
  bool chatter = false;
  std::string kind = "stable";  // stable, hopf or flip
  double metric = 0;            // mean |X_k - X_k-1| over the late samples / RMS displacement
  double growth = 0;  // fitted growth of ln |X_k - X_k-1| over the window (> 0: growing)
  double period_two = 1;        // mean |X_k - X_k-2| / mean |X_k - X_k-1|, late samples
  double nonharmonic = 0;  // share of the cutting-force spectrum off tooth-passing harmonics
  // Dominant Floquet multiplier |mu| of the periodic cut, fitted to the late samples (NaN when
  // they sit on the noise floor): > 1 growing, < 1 decaying. A smooth function of the depth near
  // the stability limit, which is what the time-domain lobes search on.
  double multiplier = std::nan("");
  double spread = 0;            // mean |X_k - X_k-1| over the late samples, m
  double free_metric = 0;  // as metric, on X_k - X_k-q (the forced motion removed; q = 1: metric)
  // How sure the verdict is, 0.5 (a coin) to 1: from the t statistic of the free spread's growth
  // over the late blocks where the trend decides, 1 where the samples saturate or sit on the floor.
  double confidence = 1;
};

// Smallest q <= q_max with q tooth periods a whole number of controller periods (to 1e-6 of a
// controller period over the q tooth periods); 1 without a controller (controller_period <= 0)
// or when none is (then the forcing is not periodic in the samples and cannot be removed).
int forced_period_samples(double tooth_period, double controller_period, int q_max = 64);

// `samples`: displacement once per tooth period; `displacement` (its size sets the metric's scale)
// and `force` (the cutting force's magnitude, for the spectrum): every step over whole tooth
// periods, `steps_per_period` per period; either may be empty.
ChatterVerdict assess_chatter(const std::vector<Eigen::Vector2d>& samples,
                              const std::vector<double>& displacement,
                              const std::vector<double>& force, int steps_per_period,
                              const ChatterSettings& settings = {});

// Share of the spectrum's energy (DC excluded) not at multiples of the tooth-passing frequency,
// over the last whole tooth periods of `signal`.
double nonharmonic_fraction(const std::vector<double>& signal, int steps_per_period);

// Dominant multiplier of once-per-period samples: the differences d_k = X_k - X_k-1 of a
// perturbed periodic motion obey the linear recurrence of its Floquet multipliers, fitted here
// as d_k = a1 d_k-1 + a2 d_k-2 (both components, least squares; a complex pair for secondary
// Hopf, a real root near -1 for flip). Only differences above `floor` (m) take part; NaN when
// fewer than 8 do.
double dominant_multiplier(const std::vector<Eigen::Vector2d>& samples, int first, double floor);
// The same fit on given differences d_k (e.g. X_k - X_k-q): d_k = a1 d_k-1 + a2 d_k-2.
double dominant_multiplier_of_differences(const std::vector<Eigen::Vector2d>& differences, int first,
                                          double floor);

}  // namespace robomill::milling
