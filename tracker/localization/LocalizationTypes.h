#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "channel/radio/ArrayLayout.h"
#include "channel/radio/Constants.h"
#include "channel/radio/Ura.h"

// Types shared by the localization stages of Sec. III-C (orientation compensation, path
// selection, WLS) and the EKF / UKF baselines. Everything here is an estimate or a static,
// known fact (BS array, ego array layout and height); no ground truth.
//
// Clock convention (docs/localization.md). The radio's receiver clock reads t + e at true time
// t, so the pseudo time of arrival F-MOMP reports is
//     delay_rx = ToA + e.
// The paper's clock offset t_off is defined by eq. (time_formu): ToA = t-hat_l + t_off, with
// t-hat_l the estimated (offset-carrying) delay, here delay_rx. Hence
//     t_off = -e,     v_c t_off = -v_c e,
// and the WLS unknown [o]_3 = v_c t_off is the negative of the receiver clock error in metres.
namespace canyon::tracker {

/// One estimated path as the localization consumes it (from F-MOMP through
/// localizationPathsFromEstimate(), or built by a test).
struct LocalizationPath {
  double gain_abs = 0.0;  ///< |alpha-hat|, linear amplitude, > 0
  /// Pseudo time of arrival on the receiver's clock, s: true ToA + receiver clock error.
  double delay_rx_s = 0.0;
  radio::Direction aoa_array_local;  ///< AoA at ego array `array`, az from its boresight, rad
  radio::Direction aod_bs_local;     ///< AoD at the BS array, az from its boresight, rad
  int array = 0;                     ///< EgoArrayLayout index, [0, radio::kNumEgoArrays)
};

/// The static, known facts the localization may use.
struct LocalizationGeometry {
  radio::BsArray bs;          ///< r_B and the BS boresight
  radio::EgoArrayLayout ego;  ///< array offsets / yaws in the vehicle frame, h_v
  double bsHeight_m() const { return bs.position_world_m.z(); }  ///< [r_B]_3
  double egoHeight_m() const { return ego.height_m; }            ///< h_v
};

/// Where the vehicle centre can be: an axis-aligned box of the world plane, m. A fact of the
/// map (the scenario derives it from its net and buildings, cosim/config/PlausibleRegion.h),
/// never a literal of the receiver. Default: the whole plane (no gate).
struct PlausibleRegion {
  Eigen::Vector2d min_m = Eigen::Vector2d::Constant(-std::numeric_limits<double>::infinity());
  Eigen::Vector2d max_m = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());

  bool contains(const Eigen::Vector2d& p) const {
    return (p.array() >= min_m.array()).all() && (p.array() <= max_m.array()).all();
  }
  /// No NaN, min_m < max_m in both coordinates (infinite bounds allowed). `type` names the
  /// options struct in the message.
  bool IsValid(std::string* why, const char* type = "PlausibleRegion") const {
    if (!min_m.array().isNaN().any() && !max_m.array().isNaN().any() &&
        (min_m.array() < max_m.array()).all())
      return true;
    if (why != nullptr)
      *why = std::string(type) +
             "::plausible_region must have min_m < max_m in x and y, no NaN (m); is (" +
             std::to_string(min_m.x()) + ", " + std::to_string(min_m.y()) + ")..(" +
             std::to_string(max_m.x()) + ", " + std::to_string(max_m.y()) + ")";
    return false;
  }
};

/// Unit vector [cos(el) cos(az), cos(el) sin(az), sin(el)] of a global direction
/// (the DoD / DoA vectors of Sec. III-C).
inline Eigen::Vector3d unitVector(const radio::Direction& global) {
  const double ce = std::cos(global.el_rad);
  return Eigen::Vector3d(ce * std::cos(global.az_rad), ce * std::sin(global.az_rad),
                         std::sin(global.el_rad));
}

/// Global direction of a (not necessarily unit) vector: az = atan2(dy, dx), el = asin(dz/|d|).
inline radio::Direction directionOf(const Eigen::Vector3d& d) {
  const double n = d.norm();
  return {std::atan2(d.y(), d.x()), n > 0.0 ? std::asin(d.z() / n) : 0.0};
}

/// |alpha| in dB (20 log10), the unit of the WLS weights.
inline double gainDb(double gain_abs) {
  return 20.0 * std::log10(gain_abs);
}

/// A path after orientation compensation, in the global frame (Sec. III-C): the quantities
/// eqs. (geo_formu)-(loc_WLS) are written in.
struct GlobalPath {
  int source_index = -1;        ///< index of the LocalizationPath it came from
  int array = 0;                ///< ego array index
  double gain_abs = 0.0;        ///< |alpha-hat_l|
  double gain_db = 0.0;         ///< 20 log10 |alpha-hat_l|
  double delay_rx_s = 0.0;      ///< t-hat_l of eq. (loc_WLS) (offset not removed), s
  double pseudo_range_m = 0.0;  ///< v_c t-hat_l, m
  radio::Direction aoa_global;  ///< theta^az = local az + array yaw + heading; theta^el
  radio::Direction aod_global;  ///< phi^az = local az + BS boresight; phi^el
  /// DoA unit vector theta_l, pointing from the ego array toward the (last) scatterer.
  Eigen::Vector3d theta = Eigen::Vector3d::Zero();
  /// DoD unit vector phi_l, pointing from the BS array toward the (first) scatterer.
  Eigen::Vector3d phi = Eigen::Vector3d::Zero();
  /// Horizontal array centre minus vehicle centre in the world, R(heading) * offset, m.
  Eigen::Vector2d array_offset_world_m = Eigen::Vector2d::Zero();
};

/// v_c t_off (paper) to the receiver clock error e of channel/synthesis/ClockOffset.h, s.
inline double clockErrorFromCTOff(double c_t_off_m) {
  return -c_t_off_m / kSpeedOfLight_mps;
}

}  // namespace canyon::tracker
