#pragma once

#include <cstdint>

// Radiation pattern of one antenna element of an array, applied by the ray tracer at both ends
// of every path (the radio applies the array factor).
namespace canyon::channel {

enum class ElementPattern : std::uint8_t {
  kIsotropic,  ///< 0 dBi in every direction
  k3gpp38901,  ///< 3GPP TR 38.901 Table 7.3-1, 8 dBi, 65 deg beamwidths, 30 dB front-back
};

/// 3GPP TR 38.901 Table 7.3-1 constants.
inline constexpr double k3gppMaxGainDbi = 8.0;
inline constexpr double k3gppBeamwidthDeg = 65.0;  ///< 3 dB beamwidth, both planes
inline constexpr double k3gppSideLobeDb = 30.0;    ///< SLA_V and A_max (front-back ratio)

/// Element gain in dBi toward a direction given in the world frame (az, el as in Path.h), for an
/// element whose boresight is horizontal at azimuth `boresight_az_world_rad`. With
/// phi = az - boresight (wrapped to [-pi, pi]) and zenith angle theta = 90 deg - el:
///   A_H(phi) = -min(12 (phi / 65 deg)^2, 30), A_V(theta) = -min(12 ((theta - 90) / 65)^2, 30),
///   G = 8 dBi - min(-(A_V + A_H), 30).
double elementGainDbi(ElementPattern pattern, double az_world_rad, double el_rad,
                      double boresight_az_world_rad);

/// elementGainDbi for a direction given relative to the boresight: azimuth offset
/// phi_off_boresight_rad in [-pi, pi] and elevation el_rad.
double elementGainDbiOffBoresight(ElementPattern pattern, double phi_off_boresight_rad,
                                  double el_rad);

/// The same as a linear power gain.
double elementPowerGain(ElementPattern pattern, double az_world_rad, double el_rad,
                        double boresight_az_world_rad);

/// Human-readable name ("isotropic", "3gpp38901") and its parser.
const char* elementPatternName(ElementPattern pattern);
bool parseElementPattern(const char* name, ElementPattern* out);

}  // namespace canyon::channel
