#include "channel/bounds/PathDistance.h"

#include <cmath>

#include "channel/radio/Ura.h"

namespace canyon::bounds {

bool PathDistanceOptions::IsValid(std::string* why) const {
  const auto positive = [](double x) { return x > 0.0 && std::isfinite(x); };
  if (!positive(delay_scale_s)) {
    if (why) *why = "delay_scale_s must be a finite number > 0";
    return false;
  }
  if (!positive(aoa_scale_rad) || !positive(aod_scale_rad)) {
    if (why) *why = "aoa_scale_rad and aod_scale_rad must be finite numbers > 0";
    return false;
  }
  return true;
}

double pathDistance(const PathPoint& a, const PathPoint& b, const PathDistanceOptions& o) {
  const auto sq = [](double x) { return x * x; };
  const double dt = (a.delay_s - b.delay_s) / o.delay_scale_s;
  const double aoa = (sq(radio::wrapToPi(a.aoa_az_rad - b.aoa_az_rad)) +
                      sq(radio::wrapToPi(a.aoa_el_rad - b.aoa_el_rad))) /
                     sq(o.aoa_scale_rad);
  const double aod = (sq(radio::wrapToPi(a.aod_az_rad - b.aod_az_rad)) +
                      sq(radio::wrapToPi(a.aod_el_rad - b.aod_el_rad))) /
                     sq(o.aod_scale_rad);
  return std::sqrt(dt * dt + aoa + aod);
}

}  // namespace canyon::bounds
