#pragma once

#include <string>

// A normalised distance between two paths of one array over delay and local angles, the
// base distance of the GOSPA metric and of the pairing of pseudo-true with true paths:
//   d = sqrt((d_tau / s_tau)^2 + (d_aoa_az^2 + d_aoa_el^2) / s_aoa^2
//            + (d_aod_az^2 + d_aod_el^2) / s_aod^2),
// angle differences wrapped to (-pi, pi]. The scales are one resolution cell: T_s in delay,
// 2 / N rad (the Rayleigh resolution of an N-element half-wavelength ULA at broadside) in
// angle, so d = 1 is one cell in any one parameter.
namespace canyon::bounds {

/// Delay and local angles of a path (plain numbers: estimates, truth or pseudo-true paths).
struct PathPoint {
  double delay_s = 0.0;
  double aoa_az_rad = 0.0, aoa_el_rad = 0.0;  ///< local to the ego array
  double aod_az_rad = 0.0, aod_el_rad = 0.0;  ///< local to the BS array
};

struct PathDistanceOptions {
  double delay_scale_s = 1e-9;        ///< s_tau, > 0. Default T_s = 1 ns.
  double aoa_scale_rad = 2.0 / 12.0;  ///< s_aoa, > 0. Default 2 / 12 (12 x 12 ego URA).
  double aod_scale_rad = 2.0 / 16.0;  ///< s_aod, > 0. Default 2 / 16 (16 x 16 BS URA).
  bool IsValid(std::string* why) const;
};

double pathDistance(const PathPoint& a, const PathPoint& b, const PathDistanceOptions& options);

}  // namespace canyon::bounds
