#pragma once

#include <string>
#include <vector>

#include "driver_model/LookaheadDriver.h"

// driver.profile: the named sets of the driver model's free parameters (docs/driver_model.md
// "Profiles"). The paper's constants (T_la, K_e, T_e, w) are the same in every profile; a
// profile sets the control noise, the neuromuscular lag and the pre-roll. Keys set in a file or
// with --set win over the profile's values.
namespace canyon::cosim {

struct DriverProfile {
  std::string name;
  double control_noise_sd = 0.0;           ///< driver.control_noise_sd
  double control_noise_corr_time_s = 0.0;  ///< driver.control_noise_corr_time_s
  double neuromuscular_lag_s = 0.0;        ///< driver.neuromuscular_lag_s
  /// driver.preroll_s: the ego has driven this long at its desired speed before step 0, so a
  /// run starts in the wander's stationary state instead of on the centreline.
  double preroll_s = 0.0;
};

/// "paper": fitted to the authors' published trajectories by `cosim calibrate-driver`
/// (results/driver-calibration/); "smooth": the earlier hand-set defaults, a smoother driver.
const std::vector<DriverProfile>& driverProfiles();
/// The profile called `name`; throws std::invalid_argument listing the profiles.
const DriverProfile& driverProfile(const std::string& name);
/// `options` with the profile's values.
driver::LookaheadDriverOptions withProfile(driver::LookaheadDriverOptions options,
                                           const DriverProfile& profile);

}  // namespace canyon::cosim
