#include "tracker/localization/FusedPoseModel.h"

#include <cmath>

#include "channel/radio/Ura.h"

namespace canyon::tracker {
namespace {

/// az, el of g and their gradients (rows) with respect to g.
struct AzEl {
  double az = 0.0, el = 0.0;
  Eigen::RowVector3d d_az, d_el;
};

AzEl azEl(const Eigen::Vector3d& g) {
  AzEl a;
  const double rho2 = g.x() * g.x() + g.y() * g.y();
  const double rho = std::sqrt(rho2);
  const double n2 = rho2 + g.z() * g.z();
  a.az = std::atan2(g.y(), g.x());
  a.el = std::atan2(g.z(), rho);
  // d atan2(y, x) = (x dy - y dx) / rho^2;  d atan2(z, rho) = (rho dz - z drho) / |g|^2.
  const double inv_rho2 = rho2 > 0.0 ? 1.0 / rho2 : 0.0;
  a.d_az << -g.y() * inv_rho2, g.x() * inv_rho2, 0.0;
  const double k = rho > 0.0 && n2 > 0.0 ? g.z() / (rho * n2) : 0.0;
  a.d_el << -g.x() * k, -g.y() * k, n2 > 0.0 ? rho / n2 : 0.0;
  return a;
}

}  // namespace

Eigen::Vector3d fusedArrayPosition(const LocalizationGeometry& geometry, int array,
                                   const FusedPoseVector& pose,
                                   Eigen::Matrix<double, 3, 4>* d_pose) {
  const Eigen::Vector2d& o = geometry.ego.arrays[static_cast<std::size_t>(array)].offset_vehicle_m;
  const double c = std::cos(pose[2]), s = std::sin(pose[2]);
  if (d_pose != nullptr) {
    *d_pose = Eigen::Matrix<double, 3, 4>::Zero();
    (*d_pose)(0, 0) = 1.0;
    (*d_pose)(1, 1) = 1.0;
    (*d_pose)(0, 2) = -s * o.x() - c * o.y();  // d R(psi) o / d psi
    (*d_pose)(1, 2) = c * o.x() - s * o.y();
  }
  return Eigen::Vector3d(pose[0] + c * o.x() - s * o.y(), pose[1] + s * o.x() + c * o.y(),
                         geometry.egoHeight_m());
}

FusedResidual fusedPathResidual(const LocalizationGeometry& geometry, const FusedSigmas& sigmas,
                                const FusedPathMeasurement& m, const FusedPoseVector& pose,
                                const Eigen::Vector3d& scatter_m, FusedPoseJacobian* d_pose,
                                FusedScatterJacobian* d_scatter) {
  Eigen::Matrix<double, 3, 4> dra;
  const Eigen::Vector3d r_a = fusedArrayPosition(geometry, m.array, pose, &dra);
  const Eigen::Vector3d& r_b = geometry.bs.position_world_m;
  // g_d, g_a and their Jacobians: LOS d g_d/d pose = dra, d g_a/d pose = -dra; NLOS
  // d g_d/ds = I, d g_a/ds = I, d g_a/d pose = -dra.
  Eigen::Vector3d g_d, g_a;
  double length = 0.0;
  Eigen::RowVector4d dlen_pose = Eigen::RowVector4d::Zero();
  Eigen::RowVector3d dlen_s = Eigen::RowVector3d::Zero();
  if (m.los) {
    g_d = r_a - r_b;
    g_a = -g_d;
    length = g_d.norm();
    dlen_pose = (g_d / length).transpose() * dra;
  } else {
    g_d = scatter_m - r_b;
    g_a = scatter_m - r_a;
    const double nd = g_d.norm(), na = g_a.norm();
    length = nd + na;
    const Eigen::RowVector3d ud = (g_d / nd).transpose(), ua = (g_a / na).transpose();
    dlen_s = ud + ua;
    dlen_pose = -ua * dra;
  }
  const AzEl d = azEl(g_d);
  const AzEl a = azEl(g_a);
  const double yaw =
      geometry.ego.arrays[static_cast<std::size_t>(m.array)].boresight_yaw_vehicle_rad;

  FusedResidual e;
  e[0] = (length - (m.pseudo_range_m + pose[3])) / sigmas.range_m;
  e[1] = radio::wrapToPi(d.az - geometry.bs.boresight_az_world_rad - m.aod_bs_local.az_rad) /
         sigmas.aod_rad;
  e[2] = (d.el - m.aod_bs_local.el_rad) / sigmas.aod_rad;
  e[3] = radio::wrapToPi(a.az - pose[2] - yaw - m.aoa_array_local.az_rad) / sigmas.aoa_rad;
  e[4] = (a.el - m.aoa_array_local.el_rad) / sigmas.aoa_rad;

  if (d_pose != nullptr) {
    FusedPoseJacobian& J = *d_pose;
    J.row(0) = dlen_pose / sigmas.range_m;
    J(0, 3) = -1.0 / sigmas.range_m;
    const double sign_d = m.los ? 1.0 : 0.0;  // g_d depends on the pose for LOS only
    J.row(1) = sign_d * d.d_az * dra / sigmas.aod_rad;
    J.row(2) = sign_d * d.d_el * dra / sigmas.aod_rad;
    J.row(3) = -a.d_az * dra / sigmas.aoa_rad;
    J(3, 2) -= 1.0 / sigmas.aoa_rad;
    J.row(4) = -a.d_el * dra / sigmas.aoa_rad;
  }
  if (d_scatter != nullptr) {
    FusedScatterJacobian& J = *d_scatter;
    if (m.los) {
      J.setZero();
    } else {
      J.row(0) = dlen_s / sigmas.range_m;
      J.row(1) = d.d_az / sigmas.aod_rad;
      J.row(2) = d.d_el / sigmas.aod_rad;
      J.row(3) = a.d_az / sigmas.aoa_rad;
      J.row(4) = a.d_el / sigmas.aoa_rad;
    }
  }
  return e;
}

}  // namespace canyon::tracker
