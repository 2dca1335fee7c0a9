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

ChatterVerdict assess_chatter(const std::vector<Eigen::Vector2d>& samples,
                              const std::vector<double>& signal, int steps_per_period,
                              const ChatterSettings& s) {
  ChatterVerdict v;
  const int K = int(samples.size());
  const int k0 = std::max(2, int(s.settle_fraction * K));
  if (K - k0 < 8) return v;
  std::vector<double> d1, d2;
  double rms = 0;
  for (int k = k0; k < K; ++k) {
    d1.push_back((samples[k] - samples[k - 1]).norm());
    d2.push_back((samples[k] - samples[k - 2]).norm());
    rms += samples[k].squaredNorm();
  }
  rms = std::sqrt(rms / (K - k0));
  if (!signal.empty()) {
    double r = 0;
    const int n = std::min<int>(int(signal.size()), (K - k0) * std::max(1, steps_per_period));
    for (int i = int(signal.size()) - n; i < int(signal.size()); ++i) r += signal[i] * signal[i];
    rms = std::max(rms, std::sqrt(r / std::max(1, n)));
  }
  const int w = std::max(2, int(d1.size()) / 5);  // early and late windows
  double early = 0, late = 0, late2 = 0;
  for (int i = 0; i < w; ++i) early += d1[i] / w;
  for (int i = int(d1.size()) - w; i < int(d1.size()); ++i) late += d1[i] / w, late2 += d2[i] / w;
  v.metric = rms > 0 ? late / rms : 0;
  // least-squares slope of ln |X_k - X_k-1| times the window length: robust to the beating of a
  // decaying transient against the critical mode
  {
    const int n = int(d1.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < n; ++i) {
      double y = std::log(d1[i] + 1e-300);
      sx += i, sy += y, sxx += double(i) * i, sxy += i * y;
    }
    double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    v.growth = slope * n;
  }
  (void)early;
  v.period_two = late > 0 ? late2 / late : 1;
  if (!signal.empty()) v.nonharmonic = nonharmonic_fraction(signal, steps_per_period);
  // Growing spread, or a large one that no longer decays (the tool leaves the cut and the
  // amplitude saturates).
  v.chatter = v.metric > s.level_min && (v.growth > 0 || (v.metric > 1 && v.growth > -0.3));
  if (v.chatter) v.kind = v.period_two < s.flip_ratio ? "flip" : "hopf";
  return v;
}

}  // namespace robomill::milling
