#include "tracker/localization/OrientationCompensation.h"

#include <cmath>

namespace canyon::tracker {

const char* toString(OrientationMode mode) {
  switch (mode) {
    case OrientationMode::kEstimated:
      return "estimated";
    case OrientationMode::kTrueOrientationForEvaluation:
      return "true_orientation_for_evaluation";
    case OrientationMode::kNone:
      return "none";
  }
  return "unknown";
}

bool compensationHeading(const OrientationInput& input, double* heading_rad, std::string* reason) {
  const double value =
      input.mode == OrientationMode::kNone ? input.nominal_heading_rad : input.heading_rad;
  if (!std::isfinite(value)) {
    if (reason != nullptr) {
      *reason =
          std::string("orientation mode '") + toString(input.mode) + "' without a finite heading";
    }
    return false;
  }
  *heading_rad = value;
  return true;
}

GlobalPath toGlobalPath(const LocalizationPath& path, int source_index, double heading_rad,
                        const LocalizationGeometry& geometry) {
  GlobalPath g;
  g.source_index = source_index;
  g.array = path.array;
  g.gain_abs = path.gain_abs;
  g.gain_db = gainDb(path.gain_abs);
  g.delay_rx_s = path.delay_rx_s;
  g.pseudo_range_m = kSpeedOfLight_mps * path.delay_rx_s;
  // theta^az = local + yaw(array) + varpi-hat (Sec. III-C); phi^az = local + BS boresight.
  g.aoa_global =
      radio::globalFromEgoLocal(geometry.ego, path.array, heading_rad, path.aoa_array_local);
  g.aod_global = radio::globalFromBsLocal(geometry.bs, path.aod_bs_local);
  g.theta = unitVector(g.aoa_global);
  g.phi = unitVector(g.aod_global);
  const Eigen::Vector2d& o = geometry.ego.arrays[static_cast<size_t>(path.array)].offset_vehicle_m;
  const double c = std::cos(heading_rad), s = std::sin(heading_rad);
  g.array_offset_world_m = Eigen::Vector2d(c * o.x() - s * o.y(), s * o.x() + c * o.y());
  return g;
}

namespace {

bool validPath(const LocalizationPath& p) {
  return std::isfinite(p.gain_abs) && p.gain_abs > 0.0 && std::isfinite(p.delay_rx_s) &&
         std::isfinite(p.aoa_array_local.az_rad) && std::isfinite(p.aoa_array_local.el_rad) &&
         std::isfinite(p.aod_bs_local.az_rad) && std::isfinite(p.aod_bs_local.el_rad) &&
         p.array >= 0 && p.array < radio::kNumEgoArrays;
}

}  // namespace

CompensationResult compensateOrientation(const std::vector<LocalizationPath>& paths,
                                         const OrientationInput& orientation,
                                         const LocalizationGeometry& geometry) {
  CompensationResult result;
  if (!compensationHeading(orientation, &result.heading_used_rad, &result.reason)) return result;
  result.ok = true;
  result.paths.reserve(paths.size());
  for (size_t i = 0; i < paths.size(); ++i) {
    if (!validPath(paths[i])) {
      result.invalid_indices.push_back(static_cast<int>(i));
      continue;
    }
    result.paths.push_back(
        toGlobalPath(paths[i], static_cast<int>(i), result.heading_used_rad, geometry));
  }
  return result;
}

}  // namespace canyon::tracker
