#include "cosim/calibration/MotionStatistics.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "tracker/common/Statistics.h"

namespace canyon::cosim {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

// Periodogram of one Hann-windowed segment of kSpectrumSegment steps, one-sided, deg^2/Hz; bins
// 0..n/2. A direct DFT with a table: 65 bins x 128 samples is cheaper than an FFT dependency.
std::vector<double> segmentPsd(const double* x_deg, double dt_s) {
  constexpr int n = kSpectrumSegment;
  struct Tables {
    std::vector<double> window, cos_ki, sin_ki;  // window(i); cos/sin(2 pi k i / n), k-major
    double window_energy = 0.0;
  };
  static const Tables t = [] {
    Tables made;
    for (int i = 0; i < n; ++i) {
      made.window.push_back(0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * i / n));
      made.window_energy += made.window.back() * made.window.back();
    }
    for (int k = 0; k <= n / 2; ++k)
      for (int i = 0; i < n; ++i) {
        made.cos_ki.push_back(std::cos(2.0 * std::numbers::pi * k * i / n));
        made.sin_ki.push_back(std::sin(2.0 * std::numbers::pi * k * i / n));
      }
    return made;
  }();
  double mu = 0.0;
  for (int i = 0; i < n; ++i) mu += x_deg[i];
  mu /= n;
  double xw[n];
  for (int i = 0; i < n; ++i) xw[i] = t.window[static_cast<std::size_t>(i)] * (x_deg[i] - mu);
  std::vector<double> psd(static_cast<std::size_t>(n / 2 + 1));
  for (int k = 0; k <= n / 2; ++k) {
    double re = 0.0, im = 0.0;
    const double* c = &t.cos_ki[static_cast<std::size_t>(k * n)];
    const double* s = &t.sin_ki[static_cast<std::size_t>(k * n)];
    for (int i = 0; i < n; ++i) {
      re += xw[i] * c[i];
      im -= xw[i] * s[i];
    }
    // |X|^2 dt / sum(w^2), doubled except at DC and Nyquist.
    const double one = (re * re + im * im) * dt_s / t.window_energy;
    psd[static_cast<std::size_t>(k)] = (k == 0 || 2 * k == n) ? one : 2.0 * one;
  }
  return psd;
}

}  // namespace

MotionStatistics motionStatistics(const std::vector<MotionTrace>& traces) {
  MotionStatistics st;
  std::vector<double> change, deviation, lateral;
  double variance_sum = 0.0, acf_num = 0.0, acf_den = 0.0, dt_s = -1.0;
  std::vector<double> psd_sum;
  int segments = 0;
  for (const MotionTrace& t : traces) {
    const int n = static_cast<int>(t.heading_rad.size());
    if (n < 3) continue;
    if (t.lateral_m.size() != t.heading_rad.size())
      throw std::invalid_argument("motionStatistics: " + t.name +
                                  ": heading and lateral series differ in length");
    if (dt_s < 0.0) dt_s = t.dt_s;
    if (std::abs(t.dt_s - dt_s) > 1e-9)
      throw std::invalid_argument("motionStatistics: " + t.name + ": step " +
                                  std::to_string(t.dt_s) + " s, the others " +
                                  std::to_string(dt_s) + " s");
    ++st.trajectories;
    st.steps += n;
    const double h_mean = mean(t.heading_rad), y_mean = mean(t.lateral_m);
    std::vector<double> dev_deg(static_cast<std::size_t>(n));
    double var = 0.0;
    for (int k = 0; k < n; ++k) {
      const double d = (t.heading_rad[static_cast<std::size_t>(k)] - h_mean) * kDeg;
      dev_deg[static_cast<std::size_t>(k)] = d;
      deviation.push_back(std::abs(d));
      var += d * d;
      lateral.push_back(std::abs(t.lateral_m[static_cast<std::size_t>(k)] - y_mean));
    }
    variance_sum += var / n;
    std::vector<double> inc(static_cast<std::size_t>(n - 1));
    for (int k = 0; k + 1 < n; ++k) {
      inc[static_cast<std::size_t>(k)] =
          dev_deg[static_cast<std::size_t>(k + 1)] - dev_deg[static_cast<std::size_t>(k)];
      change.push_back(std::abs(inc[static_cast<std::size_t>(k)]));
    }
    const double inc_mean = mean(inc);
    for (std::size_t k = 0; k < inc.size(); ++k) {
      acf_den += (inc[k] - inc_mean) * (inc[k] - inc_mean);
      if (k + 1 < inc.size()) acf_num += (inc[k] - inc_mean) * (inc[k + 1] - inc_mean);
    }
    for (int start = 0; start + kSpectrumSegment <= n; start += kSpectrumSegment / 2) {
      const std::vector<double> p = segmentPsd(&dev_deg[static_cast<std::size_t>(start)], t.dt_s);
      if (psd_sum.empty()) psd_sum.assign(p.size(), 0.0);
      for (std::size_t k = 0; k < p.size(); ++k) psd_sum[k] += p[k];
      ++segments;
    }
  }
  if (st.trajectories == 0)
    throw std::invalid_argument("motionStatistics: no trajectory of at least 3 steps");
  st.heading_change_p50_deg = tracker::percentile(change, 50);
  st.heading_deviation_p50_deg = tracker::percentile(deviation, 50);
  st.heading_deviation_p95_deg = tracker::percentile(deviation, 95);
  st.heading_sd_deg = std::sqrt(variance_sum / st.trajectories);
  st.heading_change_acf1 = acf_den > 0.0 ? acf_num / acf_den : 0.0;
  st.lateral_deviation_p95_m = tracker::percentile(lateral, 95);
  const double df = 1.0 / (kSpectrumSegment * dt_s);
  for (std::size_t k = 0; k < psd_sum.size(); ++k) {
    const double f = static_cast<double>(k) * df, p = psd_sum[k] / segments;
    st.psd_frequency_hz.push_back(f);
    st.psd_deg2_per_hz.push_back(p);
    if (f >= 0.5 && f < 2.0) st.band_low_deg2 += p * df;
    if (f >= 2.0 && f < 10.0) st.band_mid_deg2 += p * df;
    if (f >= 10.0) st.band_high_deg2 += p * df;
  }
  return st;
}

}  // namespace canyon::cosim
