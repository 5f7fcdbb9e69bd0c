#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

// Directions and polarisation of a ray segment, shared by the specular tracer, the diffuse
// scatterer and the edge diffractor, in the conventions of Path.h.
namespace canyon::channel {

/// az = atan2(dy, dx) of unit direction `u`, rad.
inline double azimuthOf(const Eigen::Vector3d& u) {
  return std::atan2(u.y(), u.x());
}

/// el = asin(dz) of unit direction `u`, rad.
inline double elevationOf(const Eigen::Vector3d& u) {
  return std::asin(std::clamp(u.z(), -1.0, 1.0));
}

/// Vertical polarisation of a wave travelling along unit `k`: e_z projected orthogonal to k.
inline Eigen::Vector3d verticalPolarisation(const Eigen::Vector3d& k) {
  Eigen::Vector3d v = Eigen::Vector3d::UnitZ() - k.z() * k;
  double norm = v.norm();
  if (norm < 1e-9) {  // travelling vertically: any transverse direction, fixed for determinism
    v = Eigen::Vector3d::UnitX() - k.x() * k;
    norm = v.norm();
  }
  return v / norm;
}

}  // namespace canyon::channel
