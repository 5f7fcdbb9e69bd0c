#include "cosim/config/DriverProfile.h"

#include <stdexcept>

namespace canyon::cosim {

const std::vector<DriverProfile>& driverProfiles() {
  // paper: `cosim calibrate-driver --dir data/authors_raytrace/ds1` (results/driver-calibration/
  // README.md) gave sigma_delta 0.524, correlation 2.8 ms (< dt: white, the paper's own
  // n_delta ~ N(0, sigma^2) per step) and T_n 7.9 ms; rounded.
  static const std::vector<DriverProfile> profiles = {
      {"paper", 0.52, 0.0, 0.01, 5.0},
      {"smooth", 0.04, 0.5, 0.1, 0.0},
  };
  return profiles;
}

const DriverProfile& driverProfile(const std::string& name) {
  std::string names;
  for (const DriverProfile& p : driverProfiles()) {
    if (p.name == name) return p;
    names += (names.empty() ? "" : ", ") + p.name;
  }
  throw std::invalid_argument("driver.profile = '" + name + "': allowed " + names);
}

driver::LookaheadDriverOptions withProfile(driver::LookaheadDriverOptions options,
                                           const DriverProfile& profile) {
  options.control_noise_sd = profile.control_noise_sd;
  options.control_noise_corr_time_s = profile.control_noise_corr_time_s;
  options.neuromuscular_lag_s = profile.neuromuscular_lag_s;
  return options;
}

}  // namespace canyon::cosim
