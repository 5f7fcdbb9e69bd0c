#include "channel/raytrace/ElementPattern.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "channel/radio/Constants.h"

namespace canyon::channel {

double elementGainDbi(ElementPattern pattern, double az_world_rad, double el_rad,
                      double boresight_az_world_rad) {
  if (pattern == ElementPattern::kIsotropic) return 0.0;
  // Azimuth off boresight, wrapped to [-180, 180] deg.
  return elementGainDbiOffBoresight(
      pattern, std::remainder(az_world_rad - boresight_az_world_rad, 2.0 * kPi), el_rad);
}

double elementGainDbiOffBoresight(ElementPattern pattern, double phi_off_boresight_rad,
                                  double el_rad) {
  if (pattern == ElementPattern::kIsotropic) return 0.0;
  const double phi_deg = radToDeg(phi_off_boresight_rad);
  const double theta_deg = 90.0 - radToDeg(el_rad);  // zenith angle
  const double a_h = -std::min(12.0 * (phi_deg / k3gppBeamwidthDeg) * (phi_deg / k3gppBeamwidthDeg),
                               k3gppSideLobeDb);
  const double dv = (theta_deg - 90.0) / k3gppBeamwidthDeg;
  const double a_v = -std::min(12.0 * dv * dv, k3gppSideLobeDb);
  return k3gppMaxGainDbi - std::min(-(a_v + a_h), k3gppSideLobeDb);
}

double elementPowerGain(ElementPattern pattern, double az_world_rad, double el_rad,
                        double boresight_az_world_rad) {
  if (pattern == ElementPattern::kIsotropic) return 1.0;
  return std::pow(10.0,
                  0.1 * elementGainDbi(pattern, az_world_rad, el_rad, boresight_az_world_rad));
}

const char* elementPatternName(ElementPattern pattern) {
  return pattern == ElementPattern::kIsotropic ? "isotropic" : "3gpp38901";
}

bool parseElementPattern(const char* name, ElementPattern* out) {
  if (std::strcmp(name, "isotropic") == 0) {
    *out = ElementPattern::kIsotropic;
    return true;
  }
  if (std::strcmp(name, "3gpp38901") == 0 || std::strcmp(name, "3gpp") == 0) {
    *out = ElementPattern::k3gpp38901;
    return true;
  }
  return false;
}

}  // namespace canyon::channel
