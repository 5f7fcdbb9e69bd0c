#include "channel/raytrace/ElementPattern.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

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
  if (pattern == ElementPattern::k3gpp38901OnBody && std::abs(phi_off_boresight_rad) > 0.5 * kPi)
    return -std::numeric_limits<double>::infinity();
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
  switch (pattern) {
    case ElementPattern::kIsotropic:
      return "isotropic";
    case ElementPattern::k3gpp38901:
      return "3gpp38901";
    case ElementPattern::k3gpp38901OnBody:
      return "3gpp38901_on_body";
  }
  return "3gpp38901";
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
  if (std::strcmp(name, "3gpp38901_on_body") == 0) {
    *out = ElementPattern::k3gpp38901OnBody;
    return true;
  }
  return false;
}

}  // namespace canyon::channel
