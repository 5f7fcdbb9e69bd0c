#pragma once

#include <cmath>
#include <complex>
#include <vector>

#include <Eigen/Core>

#include "channel/Path.h"
#include "channel/radio/ArrayLayout.h"
#include "channel/radio/Constants.h"
#include "channel/radio/Ura.h"

// Geometric test paths of the channel-tracker tests (truth, built in the tests only): LOS plus
// single bounces off the ground and a wall at y = 12 m, by the image method.
namespace canyon::tracker::test {

using channel::Path;
using radio::Direction;

inline Direction directionOf(const Eigen::Vector3d& d) {
  return {std::atan2(d.y(), d.x()), std::asin(d.z() / d.norm())};
}

/// An infinite reflecting plane with a fixed reflection coefficient.
struct ReflectingPlane {
  Eigen::Vector3d point, normal;
  double coefficient;
};

/// The ground (z = 0) and the building wall across the road (y = 12 m).
inline std::vector<ReflectingPlane> groundAndWall() {
  return {{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 1), -0.4},
          {Eigen::Vector3d(0, 12, 0), Eigen::Vector3d(0, -1, 0), 0.5}};
}

/// Image-method paths from the BS to array `a` of a car at `centre` with `heading`: LOS and
/// one bounce off each of `planes`, free-space gains lambda / (4 pi d) times the reflection
/// coefficient, phase exp(-j 2 pi d / lambda).
inline std::vector<Path> posePaths(const radio::BsArray& bs, const radio::EgoArrayLayout& layout,
                                   int a, const Eigen::Vector2d& centre, double heading,
                                   double wavelength, bool with_los = true,
                                   const std::vector<ReflectingPlane>& planes = groundAndWall()) {
  std::vector<Path> out;
  const Eigen::Vector3d b = bs.position_world_m;
  const Eigen::Vector3d r = layout.worldPosition(a, centre, heading);
  const auto add = [&](const Eigen::Vector3d& from_bs, const Eigen::Vector3d& to_rx, double length,
                       double coefficient, int order) {
    Path p;
    p.gain = coefficient * wavelength / (4.0 * kPi * length) *
             std::polar(1.0, -2.0 * kPi * length / wavelength);
    p.delay_s = length / kSpeedOfLight_mps;
    const Direction aod = directionOf(from_bs);
    const Direction aoa = directionOf(to_rx);
    p.aod_az_rad = aod.az_rad;
    p.aod_el_rad = aod.el_rad;
    p.aoa_az_rad = aoa.az_rad;
    p.aoa_el_rad = aoa.el_rad;
    p.order = order;
    // Element patterns: nothing from behind an array or outside the BS sector.
    const Direction local = radio::egoLocalFromGlobal(layout, a, heading, aoa);
    const Direction bs_local = radio::bsLocalFromGlobal(bs, aod);
    if (std::abs(local.az_rad) < degToRad(85.0) && std::abs(bs_local.az_rad) < degToRad(80.0))
      out.push_back(p);
  };
  if (with_los) add(r - b, b - r, (r - b).norm(), 1.0, 0);
  for (const ReflectingPlane& pl : planes) {
    const Eigen::Vector3d image = b - 2.0 * (b - pl.point).dot(pl.normal) * pl.normal;
    const Eigen::Vector3d d = r - image;
    const double t = (pl.point - image).dot(pl.normal) / d.dot(pl.normal);
    const Eigen::Vector3d hit = image + t * d;
    add(hit - b, hit - r, d.norm(), pl.coefficient, 1);
  }
  return out;
}

}  // namespace canyon::tracker::test
