#include "channel/radio/AcquisitionDetector.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <boost/math/special_functions/gamma.hpp>

namespace canyon::radio {

double acquisitionThreshold(int entries_per_lag, double noise_variance, int num_lags,
                            double false_alarm_probability) {
  if (entries_per_lag < 1 || !(noise_variance > 0.0) || num_lags < 1 ||
      !(false_alarm_probability > 0.0 && false_alarm_probability < 1.0)) {
    std::ostringstream os;
    os << "acquisitionThreshold: entries_per_lag = " << entries_per_lag
       << " (>= 1), noise_variance = " << noise_variance << " (> 0), num_lags = " << num_lags
       << " (>= 1), false_alarm_probability = " << false_alarm_probability << " (in (0, 1))";
    throw std::invalid_argument(os.str());
  }
  // Per lag: 1 - (1 - P_FA)^(1/D), computed without cancellation.
  const double per_lag = -std::expm1(std::log1p(-false_alarm_probability) / num_lags);
  return noise_variance * boost::math::gamma_q_inv(static_cast<double>(entries_per_lag), per_lag);
}

int detectFirstArrival(const AcquisitionSearch& search, double false_alarm_probability,
                       int search_back_lags, double peak_relative_db) {
  const int lags = static_cast<int>(search.energy.size());
  if (lags == 0) return -1;
  const double gamma = acquisitionThreshold(search.entries_per_lag, search.noise_variance, lags,
                                            false_alarm_probability);
  const auto peak = std::max_element(search.energy.begin(), search.energy.end());
  if (!(*peak > gamma)) return -1;
  const int d_max = static_cast<int>(peak - search.energy.begin());
  const double level = std::max(gamma, *peak * std::pow(10.0, -0.1 * peak_relative_db));
  for (int d = std::max(0, d_max - std::max(0, search_back_lags)); d < d_max; ++d)
    if (search.energy[static_cast<std::size_t>(d)] > level) return d;
  return d_max;
}

double windowStartFromDetection(const AcquisitionSearch& search, int lag, double guard_s) {
  const double ts = search.sample_period_s;
  return std::floor((search.start_rx_s + lag * ts - guard_s) / ts) * ts;
}

}  // namespace canyon::radio
