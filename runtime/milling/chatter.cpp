#include "milling/chatter.hpp"

#include <unsupported/Eigen/FFT>
#include <algorithm>
#include <cmath>

namespace robomill::milling {

double nonharmonic_fraction(const std::vector<double>& signal, int steps_per_period) {
  if (steps_per_period < 2) return 0;
  const int periods = int(signal.size()) / steps_per_period;
  if (periods < 4) return 0;
  const int use = std::min(periods, 64);  // the last whole periods
  const int n = use * steps_per_period;
  std::vector<double> x(signal.end() - n, signal.end());
  double mean = 0;
  for (double v : x) mean += v / n;
  for (double& v : x) v -= mean;
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> X;
  fft.fwd(X, x);
  double total = 0, off = 0;
  for (int k = 1; k <= n / 2; ++k) {
    double e = std::norm(X[k]);
    total += e;
    if (k % use != 0) off += e;  // harmonics of the tooth-passing frequency sit at multiples of use
  }
  return total > 0 ? off / total : 0;
}

int forced_period_samples(double tooth_period, double controller_period, int q_max) {
  if (!(controller_period > 0) || !(tooth_period > 0)) return 1;
  for (int q = 1; q <= q_max; ++q) {
    const double p = q * tooth_period / controller_period;
    if (std::abs(p - std::round(p)) < 1e-6 * std::max(1.0, p)) return q;
  }
  return 1;
}

double dominant_multiplier_of_differences(const std::vector<Eigen::Vector2d>& d, int first,
                                          double floor) {
  Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  int rows = 0;
  for (int k = std::max(2, first); k < int(d.size()); ++k) {
    const Eigen::Vector2d &d0 = d[k], &d1 = d[k - 1], &d2 = d[k - 2];
    const double scale = d1.norm() + d2.norm();
    if (!(scale > floor)) continue;
    // each period weighs the same, so a growing tail does not drown the early decay or vice versa
    const double w = 1 / (scale * scale);
    for (int c = 0; c < 2; ++c) {
      const Eigen::Vector2d row(d1[c], d2[c]);
      normal += w * row * row.transpose();
      rhs += w * row * d0[c];
    }
    ++rows;
  }
  if (rows < 8) return std::nan("");
  // A single real multiplier (pure flip) makes the normal matrix singular. The tiny ridge picks
  // the least-norm recurrence then, whose spurious second root is at most 1/2 in modulus.
  normal.diagonal().array() += 1e-9 * normal.trace();
  const Eigen::Vector2d a = normal.ldlt().solve(rhs);  // z^2 = a1 z + a2
  const double disc = a[0] * a[0] + 4 * a[1];
  if (disc < 0) return std::sqrt(-a[1]);
  const double r = std::sqrt(disc);
  return std::max(std::abs(a[0] + r), std::abs(a[0] - r)) / 2;
}

double dominant_multiplier(const std::vector<Eigen::Vector2d>& samples, int first, double floor) {
  std::vector<Eigen::Vector2d> d(samples.size(), Eigen::Vector2d::Zero());
  for (size_t k = 1; k < samples.size(); ++k) d[k] = samples[k] - samples[k - 1];
  return dominant_multiplier_of_differences(d, std::max(3, first), floor);
}

namespace {
// ln RMS of e over `blocks` consecutive blocks ending at its end: blocks average out the beating
// of one period against the next.
std::vector<double> block_log_rms(const std::vector<double>& e, int blocks) {
  const int n = int(e.size()), len = n / blocks;
  if (len < 1) return {};
  std::vector<double> y(blocks);
  for (int b = 0; b < blocks; ++b) {
    double r = 0;
    for (int i = n - (blocks - b) * len; i < n - (blocks - b - 1) * len; ++i) r += e[i] * e[i];
    y[b] = 0.5 * std::log(r / len + 1e-300);
  }
  return y;
}
// Straight line through y[first, last) against the block index: slope and its standard error.
void line_fit(const std::vector<double>& y, int first, int last, double& slope, double& se) {
  const int m = last - first;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int b = first; b < last; ++b) sx += b, sy += y[b], sxx += double(b) * b, sxy += b * y[b];
  const double den = m * sxx - sx * sx;
  slope = (m * sxy - sx * sy) / den;
  const double icpt = (sy - slope * sx) / m;
  double res = 0;
  for (int b = first; b < last; ++b) res += std::pow(y[b] - icpt - slope * b, 2);
  se = m > 2 ? std::sqrt(res / (m - 2) / (sxx - sx * sx / m)) : 0;
}
void block_growth(const std::vector<double>& e, int blocks, double& growth, double& t) {
  growth = 0, t = 0;
  const std::vector<double> y = block_log_rms(e, blocks);
  if (int(y.size()) < 3) return;
  double slope, se;
  line_fit(y, 0, blocks, slope, se);
  growth = slope * blocks;
  t = se > 0 ? slope / se : (slope > 0 ? 1e3 : slope < 0 ? -1e3 : 0);
}
double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }
}  // namespace

ChatterVerdict assess_chatter(const std::vector<Eigen::Vector2d>& samples,
                              const std::vector<double>& signal, const std::vector<double>& force,
                              int steps_per_period, const ChatterSettings& s) {
  ChatterVerdict v;
  const int K = int(samples.size());
  const int q = std::max(1, s.forced_period);
  const int k0 = std::max(2 * q, int(s.settle_fraction * K));
  if (K - k0 < 8) return v;
  std::vector<double> d1, d2, e;  // |X_k - X_k-1|, |X_k - X_k-2|, |X_k - X_k-q|
  std::vector<Eigen::Vector2d> free(K, Eigen::Vector2d::Zero());  // X_k - X_k-q
  for (int k = q; k < K; ++k) free[k] = samples[k] - samples[k - q];
  double rms = 0;
  for (int k = k0; k < K; ++k) {
    d1.push_back((samples[k] - samples[k - 1]).norm());
    d2.push_back((samples[k] - samples[k - 2]).norm());
    e.push_back(free[k].norm());
    rms += samples[k].squaredNorm();
  }
  rms = std::sqrt(rms / (K - k0));
  if (!signal.empty()) {
    double r = 0;
    const int n = std::min<int>(int(signal.size()), (K - k0) * std::max(1, steps_per_period));
    for (int i = int(signal.size()) - n; i < int(signal.size()); ++i) r += signal[i] * signal[i];
    rms = std::max(rms, std::sqrt(r / std::max(1, n)));
  }
  const int w = std::max(2, int(d1.size()) / 5);  // the late window
  double late = 0, late2 = 0, late_free = 0;
  for (int i = int(d1.size()) - w; i < int(d1.size()); ++i)
    late += d1[i] / w, late2 += d2[i] / w, late_free += e[i] / w;
  v.metric = rms > 0 ? late / rms : 0;
  v.free_metric = rms > 0 ? late_free / rms : 0;
  // least-squares slope of ln |X_k - X_k-q| times the window length: robust to the beating of a
  // decaying transient against the critical mode
  {
    const int n = int(e.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < n; ++i) {
      double y = std::log(e[i] + 1e-300);
      sx += i, sy += y, sxx += double(i) * i, sxy += i * y;
    }
    double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    v.growth = slope * n;
  }
  v.period_two = late > 0 ? late2 / late : 1;
  v.spread = late;
  v.multiplier = dominant_multiplier_of_differences(free, std::max(k0, q + 2), s.level_min * rms);
  if (!force.empty()) v.nonharmonic = nonharmonic_fraction(force, steps_per_period);
  double block_total = 0, block_t = 0;
  block_growth(e, 8, block_total, block_t);
  // Samples on the noise floor: converged. Otherwise the fitted multiplier decides; a spread of
  // the order of the feed is saturated chatter (the tool leaves the cut, the amplitude stops
  // growing and the fit sees |mu| near 1). Without a usable fit, the trend of the spread decides,
  // a large spread that no longer decays counting as saturated.
  const bool saturated_fallback = v.metric > 1 && v.growth > -0.3;
  bool by_trend = false;
  if (v.metric <= s.level_min || v.free_metric <= s.level_min) {
    v.chatter = false;  // converged, or only the forced motion is left
  } else if (s.feed_per_tooth > 0 && late > s.saturation_spread * s.feed_per_tooth) {
    // (on the samples themselves: saturated flip chatter repeats every 2 samples, so with an even
    // q it cancels in X_k - X_k-q as the forced motion does)
    v.chatter = true;
  } else if (std::isfinite(v.multiplier)) {
    v.chatter = (v.multiplier > 1 && v.growth >= s.min_window_growth) ||
                (s.feed_per_tooth == 0 && saturated_fallback);
    by_trend = !(s.feed_per_tooth == 0 && saturated_fallback);
  } else {
    v.chatter = v.growth > 0 || saturated_fallback;
    by_trend = !saturated_fallback;
  }
  if (by_trend && s.saturation_horizon > 0 && s.feed_per_tooth > 0) {
    // Exponential growth (an unstable free vibration) keeps its rate until the tool leaves the
    // cut, in every block; a stable mode driven towards a bounded forced or noise-driven level
    // slows down, and one kicked by a disturbance jumps once and decays. So each of the last three
    // blocks must grow, the later half of the window's blocks at least half as fast as the earlier
    // half, and at the slowest of those rates the spread must reach saturation within the horizon.
    const int blocks = 8;
    const std::vector<double> y = block_log_rms(e, blocks);
    double g1 = 0, se1 = 0, g2 = 0, se2 = 0, g_min = 0;
    if (int(y.size()) == blocks) {
      line_fit(y, 0, blocks / 2, g1, se1), line_fit(y, blocks / 2, blocks, g2, se2);
      g_min = std::min({y[blocks - 3] - y[blocks - 4], y[blocks - 2] - y[blocks - 3], y[blocks - 1] - y[blocks - 2]});
    }
    const double need = y.empty() ? 0 : std::log(s.saturation_spread * s.feed_per_tooth) - y.back();
    const double window = blocks * s.saturation_horizon;  // blocks in the horizon
    // The confidence: these margins against the uncertainty of the rates, from the blocks' scatter
    // about their line but at least that of a scatter of a quarter of an e-fold per block (a
    // narrow-band vibration's RMS over a few tens of periods wanders by about that from block to
    // block, which four blocks under-estimate): 0.25 / sqrt(5) per block for a slope of 4 blocks.
    const double se_floor = 0.25 / std::sqrt(5.0);
    const double se = std::max(se2, se_floor);
    const double z_reach = (std::min(g_min, g2) * window - need) / (se * window);
    const double z_rate = std::min(g_min, g2 - 0.5 * std::max(g1, 0.0)) / std::max(std::hypot(se2, 0.5 * se1), se_floor);
    v.growth = g2 * blocks;  // the later half's rate over the window
    v.chatter = z_reach > 0 && z_rate > 0;
    v.confidence = normal_cdf(v.chatter ? std::min(z_reach, z_rate) : std::max(-z_reach, -z_rate));
  } else if (by_trend) {
    const double p_grows = normal_cdf(block_t);
    v.confidence = v.chatter ? p_grows : 1 - p_grows;
  }
  if (v.chatter) v.kind = v.period_two < s.flip_ratio ? "flip" : "hopf";
  return v;
}

}  // namespace robomill::milling
