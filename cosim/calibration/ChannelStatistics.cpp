#include "cosim/calibration/ChannelStatistics.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "tracker/common/Statistics.h"

namespace canyon::cosim {
namespace {

double wrapToPi(double rad) {
  const double two_pi = 2.0 * std::numbers::pi;
  double r = std::fmod(rad + std::numbers::pi, two_pi);
  if (r <= 0.0) r += two_pi;
  return r - std::numbers::pi;
}

}  // namespace

ChannelStatistics channelStatistics(const std::vector<channel::Path>& paths, int max_paths) {
  if (max_paths < 1) throw std::invalid_argument("channelStatistics: max_paths must be >= 1");
  struct Item {
    double power, delay_s, az_rad;
    int order;
  };
  std::vector<Item> items;
  items.reserve(paths.size());
  for (const channel::Path& p : paths) {
    const double power = std::norm(p.gain);
    if (power > 0.0) items.push_back({power, p.delay_s, p.aoa_az_rad, p.order});
  }
  std::stable_sort(items.begin(), items.end(),
                   [](const Item& a, const Item& b) { return a.power > b.power; });
  if (static_cast<int>(items.size()) > max_paths) items.resize(max_paths);

  ChannelStatistics st;
  st.num_paths = static_cast<int>(items.size());
  if (items.empty()) return st;
  const double p_max = items.front().power;
  st.los_strongest = items.front().order == 0;
  for (const Item& it : items) st.has_los = st.has_los || it.order == 0;
  double total = 0.0;
  for (const Item& it : items) {
    const double rel_db = 10.0 * std::log10(it.power / p_max);
    st.within_10db += rel_db >= -10.0 ? 1 : 0;
    st.within_20db += rel_db >= -20.0 ? 1 : 0;
    total += it.power;
  }
  st.second_rel_db = items.size() >= 2 ? 10.0 * std::log10(items[1].power / p_max)
                                       : std::numeric_limits<double>::quiet_NaN();
  double mean_delay_s = 0.0;
  std::complex<double> resultant{0.0, 0.0};
  for (const Item& it : items) {
    const double w = it.power / total;
    mean_delay_s += w * it.delay_s;
    resultant += w * std::polar(1.0, it.az_rad);
  }
  const double mu_rad = std::arg(resultant);
  double var_delay = 0.0, sum_d = 0.0, sum_d2 = 0.0;
  for (const Item& it : items) {
    const double w = it.power / total;
    var_delay += w * (it.delay_s - mean_delay_s) * (it.delay_s - mean_delay_s);
    const double d = wrapToPi(it.az_rad - mu_rad);
    sum_d += w * d;
    sum_d2 += w * d * d;
  }
  st.rms_delay_spread_s = std::sqrt(var_delay);
  st.aoa_az_spread_rad = std::sqrt(std::max(0.0, sum_d2 - sum_d * sum_d));
  return st;
}

ChannelStatisticsMedians medianStatistics(const std::vector<ChannelStatistics>& samples) {
  std::vector<double> n10, n20, second, delay, az;
  int los = 0, los_strongest = 0;
  for (const ChannelStatistics& s : samples) {
    los += s.has_los ? 1 : 0;
    los_strongest += s.los_strongest ? 1 : 0;
    if (s.num_paths == 0) continue;
    n10.push_back(s.within_10db);
    n20.push_back(s.within_20db);
    if (s.num_paths >= 2) second.push_back(s.second_rel_db);
    delay.push_back(s.rms_delay_spread_s);
    az.push_back(s.aoa_az_spread_rad);
  }
  if (n10.empty()) throw std::invalid_argument("medianStatistics: no array-snapshot has a path");
  ChannelStatisticsMedians m;
  m.samples = static_cast<int>(n10.size());
  m.los_share = static_cast<double>(los) / static_cast<double>(samples.size());
  m.los_strongest_share = static_cast<double>(los_strongest) / static_cast<double>(samples.size());
  m.within_10db = tracker::percentile(n10, 50);
  m.within_20db = tracker::percentile(n20, 50);
  m.second_rel_db =
      second.empty() ? std::numeric_limits<double>::quiet_NaN() : tracker::percentile(second, 50);
  m.rms_delay_spread_s = tracker::percentile(delay, 50);
  m.aoa_az_spread_rad = tracker::percentile(az, 50);
  return m;
}

}  // namespace canyon::cosim
