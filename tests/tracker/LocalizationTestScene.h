#pragma once

// The shared geometric test scene of the localization tests: LOS, first-order reflections off
// the walls y = +6 and y = -24 and the ground, and synthetic second-order paths, built from the
// geometry (truth) for the tests only.
#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>
#include "tracker/localization/LocalizationMetrics.h"
#include "tracker/localization/OrientationCompensation.h"
#include "tracker/localization/PathSelection.h"
#include "tracker/localization/WlsLocalizer.h"

namespace canyon::tracker {

namespace test_scene {

// Vehicle poses in the canyon the localization tests solve at.
struct Pose {
  Eigen::Vector2d centre;
  double heading;
};

inline const Pose kPoses[] = {
    {Eigen::Vector2d(100.0, -1.75), 0.0},
    {Eigen::Vector2d(140.0, -5.25), 0.1},
    {Eigen::Vector2d(60.0, -1.75), -0.05},
    {Eigen::Vector2d(185.0, -8.75), 0.02},
};

struct Plane {
  Eigen::Vector3d point;
  Eigen::Vector3d normal;  // unit
};

inline Eigen::Vector3d mirror(const Eigen::Vector3d& p, const Plane& pl) {
  return p - 2.0 * (p - pl.point).dot(pl.normal) * pl.normal;
}

// Where the segment a -> b crosses the plane; false if it does not (strictly inside).
inline bool crossing(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Plane& pl,
                     Eigen::Vector3d* at) {
  const double den = (b - a).dot(pl.normal);
  if (std::abs(den) < 1e-12) return false;
  const double s = (pl.point - a).dot(pl.normal) / den;
  if (!(s > 1e-9 && s < 1.0 - 1e-9)) return false;
  *at = a + s * (b - a);
  return true;
}

inline const Plane kWallNorth{Eigen::Vector3d(0, 6, 0), Eigen::Vector3d(0, 1, 0)};
inline const Plane kWallSouth{Eigen::Vector3d(0, -24, 0), Eigen::Vector3d(0, 1, 0)};
inline const Plane kGround{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 1)};
inline const Plane kCanopy{Eigen::Vector3d(0, 0, 8), Eigen::Vector3d(0, 0, 1)};  // synthetic

// Path kinds (the out parameter `kinds`).
inline constexpr int kLos = 0, kNorth = 1, kSouth = 2, kGroundBounce = 3;

inline double freeSpaceAmplitude(double length_m) {
  const double lambda = kSpeedOfLight_mps / 73e9;
  return lambda / (4.0 * kPi * length_m);
}

inline LocalizationPath makePath(const LocalizationGeometry& g, int array, double heading,
                                 const Eigen::Vector3d& theta, const Eigen::Vector3d& phi,
                                 double length, double clock_error_s, double amplitude) {
  LocalizationPath p;
  p.array = array;
  p.gain_abs = amplitude;
  p.delay_rx_s = length / kSpeedOfLight_mps + clock_error_s;  // true ToA + receiver clock error
  p.aoa_array_local = radio::egoLocalFromGlobal(g.ego, array, heading, directionOf(theta));
  p.aod_bs_local = radio::bsLocalFromGlobal(g.bs, directionOf(phi));
  return p;
}

inline bool visible(const LocalizationPath& p) {
  return std::abs(p.aoa_array_local.az_rad) < kPi / 2 && std::abs(p.aod_bs_local.az_rad) < kPi / 2;
}

// LOS and first-order reflections (walls y = +6, y = -24, ground) for every array. kinds and
// d_theta (array-to-scatterer distance, 0 for LOS) are optional outputs.
inline std::vector<LocalizationPath> firstOrderPaths(const LocalizationGeometry& g,
                                                     const Eigen::Vector2d& centre, double heading,
                                                     double clock_error_s, bool visible_only,
                                                     std::vector<int>* kinds,
                                                     std::vector<double>* d_theta) {
  std::vector<LocalizationPath> out;
  const Eigen::Vector3d r_b = g.bs.position_world_m;
  const Plane planes[3] = {kWallNorth, kWallSouth, kGround};
  const double coefficient[3] = {0.5, 0.4, 0.3};
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const Eigen::Vector3d r_a = g.ego.worldPosition(a, centre, heading);
    {
      const Eigen::Vector3d d = r_a - r_b;
      LocalizationPath p = makePath(g, a, heading, -d.normalized(), d.normalized(), d.norm(),
                                    clock_error_s, freeSpaceAmplitude(d.norm()));
      if (!visible_only || visible(p)) {
        out.push_back(p);
        if (kinds) kinds->push_back(kLos);
        if (d_theta) d_theta->push_back(0.0);
      }
    }
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d image = mirror(r_b, planes[k]);
      Eigen::Vector3d at;
      if (!crossing(image, r_a, planes[k], &at)) continue;
      const double length = (r_a - image).norm();
      LocalizationPath p =
          makePath(g, a, heading, (at - r_a).normalized(), (at - r_b).normalized(), length,
                   clock_error_s, coefficient[k] * freeSpaceAmplitude(length));
      if (visible_only && !visible(p)) continue;
      out.push_back(p);
      if (kinds) kinds->push_back(1 + k);
      if (d_theta) d_theta->push_back((at - r_a).norm());
    }
  }
  return out;
}

// Second-order path BS -> plane1 -> plane2 -> array; false if it does not exist.
inline bool secondOrderPath(const LocalizationGeometry& g, const Eigen::Vector2d& centre,
                            double heading, int array, int plane1, int plane2, double clock_error_s,
                            LocalizationPath* out) {
  const Plane planes[4] = {kWallNorth, kWallSouth, kGround, kCanopy};
  const Plane& p1 = planes[plane1];
  const Plane& p2 = planes[plane2];
  const Eigen::Vector3d r_b = g.bs.position_world_m;
  const Eigen::Vector3d r_a = g.ego.worldPosition(array, centre, heading);
  const Eigen::Vector3d b1 = mirror(r_b, p1);
  const Eigen::Vector3d b2 = mirror(b1, p2);
  Eigen::Vector3d at2, at1;
  if (!crossing(b2, r_a, p2, &at2)) return false;
  if (!crossing(b1, at2, p1, &at1)) return false;
  const double length = (r_a - b2).norm();
  *out = makePath(g, array, heading, (at2 - r_a).normalized(), (at1 - r_b).normalized(), length,
                  clock_error_s, 0.2 * freeSpaceAmplitude(length));
  return true;
}

}  // namespace test_scene

}  // namespace canyon::tracker
