#pragma once

#include <cstdint>

// Radiation pattern of one antenna element of an array, applied by the ray tracer at both ends
// of every path (the radio applies the array factor).
namespace canyon::channel {

enum class ElementPattern : std::uint8_t {
  kIsotropic,  ///< 0 dBi in every direction
  k3gpp38901,  ///< 3GPP TR 38.901 Table 7.3-1, 8 dBi, 65 deg beamwidths, 30 dB front-back
  /// k3gpp38901 mounted on a conducting body (the car's metal skin as the panel's ground
  /// plane): the same in the front half-space, nothing from behind the panel's plane
  /// (|az - boresight| > 90 deg). The 30 dB floor of k3gpp38901 is the back lobe of a
  /// free-standing panel; behind a panel on the body lies the body (docs/ray_tracer.md, "The
  /// ego's body").
  k3gpp38901OnBody,
};

/// 3GPP TR 38.901 Table 7.3-1 constants.
inline constexpr double k3gppMaxGainDbi = 8.0;
inline constexpr double k3gppBeamwidthDeg = 65.0;  ///< 3 dB beamwidth, both planes
inline constexpr double k3gppSideLobeDb = 30.0;    ///< SLA_V and A_max (front-back ratio)

/// Element gain in dBi toward a direction given in the world frame (az, el as in Path.h), for an
/// element whose boresight is horizontal at azimuth `boresight_az_world_rad`. With
/// phi = az - boresight (wrapped to [-pi, pi]) and zenith angle theta = 90 deg - el:
///   A_H(phi) = -min(12 (phi / 65 deg)^2, 30), A_V(theta) = -min(12 ((theta - 90) / 65)^2, 30),
///   G = 8 dBi - min(-(A_V + A_H), 30);
/// k3gpp38901OnBody: G as above for |phi| <= 90 deg, -infinity (power gain 0) behind.
double elementGainDbi(ElementPattern pattern, double az_world_rad, double el_rad,
                      double boresight_az_world_rad);

/// elementGainDbi for a direction given relative to the boresight: azimuth offset
/// phi_off_boresight_rad in [-pi, pi] and elevation el_rad.
double elementGainDbiOffBoresight(ElementPattern pattern, double phi_off_boresight_rad,
                                  double el_rad);

/// The same as a linear power gain.
double elementPowerGain(ElementPattern pattern, double az_world_rad, double el_rad,
                        double boresight_az_world_rad);

/// Human-readable name ("isotropic", "3gpp38901", "3gpp38901_on_body") and its parser.
const char* elementPatternName(ElementPattern pattern);
bool parseElementPattern(const char* name, ElementPattern* out);

}  // namespace canyon::channel
