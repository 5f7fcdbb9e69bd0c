#include "tracker/fmomp/BackLobeResolver.h"

#include <algorithm>
#include <cmath>

#include "channel/radio/Ura.h"

namespace canyon::tracker {
namespace {

bool fail(std::string* why, const char* field, double value, const char* range) {
  if (why != nullptr)
    *why = std::string("BackLobeOptions::") + field + " = " + std::to_string(value) + ": allowed " +
           range;
  return false;
}

Eigen::Vector3d unit(const radio::Direction& d) {
  return Eigen::Vector3d(std::cos(d.el_rad) * std::cos(d.az_rad),
                         std::cos(d.el_rad) * std::sin(d.az_rad), std::sin(d.el_rad));
}

double angleBetween(const radio::Direction& a, const radio::Direction& b) {
  return std::acos(std::clamp(unit(a).dot(unit(b)), -1.0, 1.0));
}

/// Horizontal element attenuation at local azimuth az, dB (BackLobeOptions).
double attenuation_db(const BackLobeOptions& o, double az_rad) {
  const double x = std::abs(az_rad) / o.element_beamwidth_rad;
  return std::min(12.0 * x * x, o.element_max_attenuation_db);
}

}  // namespace

bool BackLobeOptions::IsValid(std::string* why) const {
  if (!(element_beamwidth_rad > 0.0 && element_beamwidth_rad <= kPi))
    return fail(why, "element_beamwidth_rad", element_beamwidth_rad, "(0, pi]");
  if (!(element_max_attenuation_db > 0.0 && std::isfinite(element_max_attenuation_db)))
    return fail(why, "element_max_attenuation_db", element_max_attenuation_db, "> 0");
  if (!(gain_ratio_tolerance_db >= 0.0 && std::isfinite(gain_ratio_tolerance_db)))
    return fail(why, "gain_ratio_tolerance_db", gain_ratio_tolerance_db, ">= 0");
  if (!(aod_tolerance_rad > 0.0 && aod_tolerance_rad <= kPi / 2.0))
    return fail(why, "aod_tolerance_rad", aod_tolerance_rad, "(0, pi/2]");
  if (!(direction_tolerance_rad > 0.0 && direction_tolerance_rad <= kPi / 2.0))
    return fail(why, "direction_tolerance_rad", direction_tolerance_rad, "(0, pi/2]");
  if (!(delay_slack_s >= 0.0 && std::isfinite(delay_slack_s)))
    return fail(why, "delay_slack_s", delay_slack_s, ">= 0");
  return true;
}

int oppositeArray(const radio::EgoArrayLayout& layout, int array) {
  for (int b = 0; b < radio::kNumEgoArrays; ++b) {
    const double d = radio::wrapToPi(layout.arrays[b].boresight_yaw_vehicle_rad -
                                     layout.arrays[array].boresight_yaw_vehicle_rad - kPi);
    if (b != array && std::abs(d) < degToRad(10.0)) return b;
  }
  return -1;
}

int resolveBackLobes(const radio::EgoArrayLayout& layout, const BackLobeOptions& options,
                     std::array<ArrayChannelEstimate, radio::kNumEgoArrays>* estimates) {
  if (!options.enabled) return 0;
  // Decide on the unmodified estimates first, then mirror: a path's partner is judged by what
  // F-MOMP reported, not by an earlier decision of this loop.
  std::array<std::array<bool, kMaxFMompPaths>, radio::kNumEgoArrays> mirror{};
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const int b = oppositeArray(layout, a);
    if (b < 0) continue;
    const ArrayChannelEstimate& ea = (*estimates)[a];
    const ArrayChannelEstimate& eb = (*estimates)[b];
    const double yaw_a = layout.arrays[a].boresight_yaw_vehicle_rad;
    const double yaw_b = layout.arrays[b].boresight_yaw_vehicle_rad;
    const double max_delay_diff_s =
        (layout.arrays[a].offset_vehicle_m - layout.arrays[b].offset_vehicle_m).norm() /
            kSpeedOfLight_mps +
        options.delay_slack_s;
    for (int i = 0; i < static_cast<int>(ea.paths.size()) && i < kMaxFMompPaths; ++i) {
      const PathEstimate& p = ea.paths[i];
      if (!p.detected) continue;
      const double reported = yaw_a + p.aoa_local.az_rad;
      const double mirrored = yaw_a + kPi - p.aoa_local.az_rad;
      for (const PathEstimate& q : eb.paths) {
        if (!q.detected) continue;
        if (!(std::abs(p.gain) > 0.0)) continue;
        const double ratio_db = 20.0 * std::log10(std::abs(q.gain) / std::abs(p.gain));
        const double predicted_db = attenuation_db(options, kPi - std::abs(p.aoa_local.az_rad)) -
                                    attenuation_db(options, q.aoa_local.az_rad);
        if (ratio_db < std::max(0.0, predicted_db - options.gain_ratio_tolerance_db)) continue;
        if (std::abs(p.delay_rx_s - q.delay_rx_s) > max_delay_diff_s) continue;
        if (angleBetween(p.aod_local, q.aod_local) > options.aod_tolerance_rad) continue;
        const double seen_by_b = yaw_b + q.aoa_local.az_rad;
        const double d_mirrored = std::abs(radio::wrapToPi(mirrored - seen_by_b));
        const double d_reported = std::abs(radio::wrapToPi(reported - seen_by_b));
        if (d_mirrored <= options.direction_tolerance_rad && d_mirrored < d_reported) {
          mirror[a][i] = true;
          break;
        }
      }
    }
  }
  int count = 0;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    ArrayChannelEstimate& e = (*estimates)[a];
    for (int i = 0; i < static_cast<int>(e.paths.size()) && i < kMaxFMompPaths; ++i) {
      if (!mirror[a][i]) continue;
      PathEstimate& p = e.paths[i];
      p.aoa_local.az_rad = radio::wrapToPi(kPi - p.aoa_local.az_rad);
      p.back_lobe = true;
      if (i < e.z.rows()) e.z(i, kZAoaAz) = p.aoa_local.az_rad;
      ++count;
    }
  }
  return count;
}

}  // namespace canyon::tracker
