#include "channel/bounds/PoseFisher.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "channel/bounds/FisherAlgebra.h"
#include "channel/radio/Constants.h"
#include "channel/radio/Ura.h"

namespace canyon::bounds {
namespace {

/// az = atan2(d_y, d_x), el = atan2(d_z, rho) of a direction vector and their gradients.
struct DirectionGradient {
  double az, el;
  Eigen::RowVector3d d_az, d_el;
};
DirectionGradient directionGradient(const Eigen::Vector3d& d) {
  const double rho2 = d.x() * d.x() + d.y() * d.y();
  const double rho = std::sqrt(rho2);
  const double n2 = rho2 + d.z() * d.z();
  DirectionGradient g;
  g.az = std::atan2(d.y(), d.x());
  g.el = std::atan2(d.z(), rho);
  g.d_az << -d.y() / rho2, d.x() / rho2, 0.0;
  g.d_el << -d.x() * d.z() / (rho * n2), -d.y() * d.z() / (rho * n2), rho / n2;
  return g;
}

Eigen::Vector3d arrayPosition(const PoseState& pose, int array,
                              const radio::EgoArrayLayout& layout) {
  return layout.worldPosition(array, pose.center_m, pose.heading_rad);
}

/// d r_a / d [x, y, heading].
Eigen::Matrix3d arrayPositionJacobian(const PoseState& pose, int array,
                                      const radio::EgoArrayLayout& layout) {
  const double c = std::cos(pose.heading_rad), s = std::sin(pose.heading_rad);
  const Eigen::Vector2d& o = layout.arrays[static_cast<std::size_t>(array)].offset_vehicle_m;
  Eigen::Matrix3d j = Eigen::Matrix3d::Zero();
  j(0, 0) = 1.0;
  j(1, 1) = 1.0;
  j(0, 2) = -s * o.x() - c * o.y();
  j(1, 2) = c * o.x() - s * o.y();
  return j;
}

double aoaLocalAz(double global_az, const PoseState& pose, int array,
                  const radio::EgoArrayLayout& layout) {
  return radio::wrapToPi(global_az - layout.worldBoresightAz(array, pose.heading_rad));
}

}  // namespace

Vector5d losParameters(const PoseState& pose, int array, const radio::BsArray& bs,
                       const radio::EgoArrayLayout& layout) {
  const Eigen::Vector3d d = arrayPosition(pose, array, layout) - bs.position_world_m;
  const DirectionGradient aod = directionGradient(d), aoa = directionGradient(-d);
  Vector5d p;
  p << (d.norm() + pose.clock_m) / kSpeedOfLight_mps, aoaLocalAz(aoa.az, pose, array, layout),
      aoa.el, radio::wrapToPi(aod.az - bs.boresight_az_world_rad), aod.el;
  return p;
}

Vector5d reflectionParameters(const PoseState& pose, const Eigen::Vector3d& scatterer_m, int array,
                              const radio::BsArray& bs, const radio::EgoArrayLayout& layout) {
  const Eigen::Vector3d from_bs = scatterer_m - bs.position_world_m;
  const Eigen::Vector3d from_array = scatterer_m - arrayPosition(pose, array, layout);
  const DirectionGradient aod = directionGradient(from_bs), aoa = directionGradient(from_array);
  Vector5d p;
  p << (from_bs.norm() + from_array.norm() + pose.clock_m) / kSpeedOfLight_mps,
      aoaLocalAz(aoa.az, pose, array, layout), aoa.el,
      radio::wrapToPi(aod.az - bs.boresight_az_world_rad), aod.el;
  return p;
}

Eigen::Matrix<double, 5, 4> losJacobian(const PoseState& pose, int array, const radio::BsArray& bs,
                                        const radio::EgoArrayLayout& layout) {
  const Eigen::Vector3d d = arrayPosition(pose, array, layout) - bs.position_world_m;
  const Eigen::Matrix3d dr = arrayPositionJacobian(pose, array, layout);  // d r_a / d [x y h]
  const DirectionGradient aod = directionGradient(d), aoa = directionGradient(-d);
  Eigen::Matrix<double, 5, 4> j = Eigen::Matrix<double, 5, 4>::Zero();
  j.block<1, 3>(kDelay, 0) = d.normalized().transpose() * dr / kSpeedOfLight_mps;
  j(kDelay, 3) = 1.0 / kSpeedOfLight_mps;
  j.block<1, 3>(kAoaAz, 0) = -aoa.d_az * dr;  // the AoA points along -d
  j(kAoaAz, 2) -= 1.0;                        // local az = global az - heading - yaw
  j.block<1, 3>(kAoaEl, 0) = -aoa.d_el * dr;
  j.block<1, 3>(kAodAz, 0) = aod.d_az * dr;
  j.block<1, 3>(kAodEl, 0) = aod.d_el * dr;
  return j;
}

Eigen::Matrix<double, 5, 7> reflectionJacobian(const PoseState& pose,
                                               const Eigen::Vector3d& scatterer_m, int array,
                                               const radio::BsArray& bs,
                                               const radio::EgoArrayLayout& layout) {
  const Eigen::Vector3d from_bs = scatterer_m - bs.position_world_m;
  const Eigen::Vector3d from_array = scatterer_m - arrayPosition(pose, array, layout);
  const Eigen::Matrix3d dr = arrayPositionJacobian(pose, array, layout);
  const DirectionGradient aod = directionGradient(from_bs), aoa = directionGradient(from_array);
  Eigen::Matrix<double, 5, 7> j = Eigen::Matrix<double, 5, 7>::Zero();
  const Eigen::RowVector3d u_bs = from_bs.normalized().transpose();
  const Eigen::RowVector3d u_array = from_array.normalized().transpose();
  // Pose columns: only the array end moves (from_array = s - r_a).
  j.block<1, 3>(kDelay, 0) = -u_array * dr / kSpeedOfLight_mps;
  j(kDelay, 3) = 1.0 / kSpeedOfLight_mps;
  j.block<1, 3>(kAoaAz, 0) = -aoa.d_az * dr;
  j(kAoaAz, 2) -= 1.0;
  j.block<1, 3>(kAoaEl, 0) = -aoa.d_el * dr;
  // Scatterer columns.
  j.block<1, 3>(kDelay, 4) = (u_bs + u_array) / kSpeedOfLight_mps;
  j.block<1, 3>(kAoaAz, 4) = aoa.d_az;
  j.block<1, 3>(kAoaEl, 4) = aoa.d_el;
  j.block<1, 3>(kAodAz, 4) = aod.d_az;
  j.block<1, 3>(kAodEl, 4) = aod.d_el;
  return j;
}

std::optional<Eigen::Vector3d> singleBounceScatterer(const channel::Path& path,
                                                     const Eigen::Vector3d& array_m,
                                                     const radio::BsArray& bs) {
  const double ce = std::cos(path.aod_el_rad);
  const Eigen::Vector3d u(ce * std::cos(path.aod_az_rad), ce * std::sin(path.aod_az_rad),
                          std::sin(path.aod_el_rad));
  const Eigen::Vector3d delta = array_m - bs.position_world_m;
  const double length = kSpeedOfLight_mps * path.delay_s;
  const double denominator = 2.0 * (length - u.dot(delta));
  if (!(denominator > 0.0)) return std::nullopt;
  const double d = (length * length - delta.squaredNorm()) / denominator;
  if (!(d > 0.0 && d < length)) return std::nullopt;
  return Eigen::Vector3d(bs.position_world_m + d * u);
}

PoseBound poseBound(const std::array<ArrayChannelFisher, radio::kNumEgoArrays>& channels,
                    const channel::PathSet& paths, const Eigen::Vector2d& center_m,
                    double heading_rad, const radio::BsArray& bs,
                    const radio::EgoArrayLayout& layout, FisherInverse method) {
  PoseBound out;
  const PoseState pose{center_m, heading_rad, 0.0};
  Eigen::Matrix4d total = Eigen::Matrix4d::Zero();
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const ArrayChannelFisher& ch = channels[static_cast<std::size_t>(a)];
    if (ch.paths.empty() || ch.information.rows() == 0) continue;
    const Eigen::Vector3d r_a = layout.worldPosition(a, center_m, heading_rad);
    // Paths with a pose model (LOS, first order with a scatterer) first, the others after.
    std::vector<int> used, other;  // positions in ch.paths
    std::vector<std::optional<Eigen::Vector3d>> scatterer;
    for (std::size_t k = 0; k < ch.paths.size(); ++k) {
      const channel::Path& p =
          paths[static_cast<std::size_t>(a)][static_cast<std::size_t>(ch.paths[k])];
      std::optional<Eigen::Vector3d> s;
      if (p.order == 1) s = singleBounceScatterer(p, r_a, bs);
      if (p.order == 0 || s) {
        used.push_back(static_cast<int>(k));
        scatterer.push_back(s);
      } else {
        other.push_back(static_cast<int>(k));
      }
    }
    if (used.empty()) continue;
    std::vector<int> order;
    for (int k : used)
      for (int t = 0; t < kNumPathParameters; ++t) order.push_back(kNumPathParameters * k + t);
    for (int k : other)
      for (int t = 0; t < kNumPathParameters; ++t) order.push_back(kNumPathParameters * k + t);
    const Eigen::Index n = static_cast<Eigen::Index>(order.size());
    Eigen::MatrixXd permuted(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j)
        permuted(i, j) =
            ch.information(order[static_cast<std::size_t>(i)], order[static_cast<std::size_t>(j)]);
    const int keep = kNumPathParameters * static_cast<int>(used.size());
    Eigen::MatrixXd g;
    if (!schurComplement(permuted, keep, &g, method)) continue;
    // T: rows 5 per used path, columns [x, y, heading, b] and 3 per scatterer.
    int reflections = 0;
    for (const auto& s : scatterer) reflections += s ? 1 : 0;
    Eigen::MatrixXd t = Eigen::MatrixXd::Zero(keep, 4 + 3 * reflections);
    int r = 0;
    for (std::size_t k = 0; k < used.size(); ++k) {
      const Eigen::Index row = kNumPathParameters * static_cast<Eigen::Index>(k);
      if (scatterer[k]) {
        const Eigen::Matrix<double, 5, 7> jr =
            reflectionJacobian(pose, *scatterer[k], a, bs, layout);
        t.block<5, 4>(row, 0) = jr.leftCols<4>();
        t.block<5, 3>(row, 4 + 3 * r) = jr.rightCols<3>();
        ++r;
      } else {
        t.block<5, 4>(row, 0) = losJacobian(pose, a, bs, layout);
      }
    }
    const Eigen::MatrixXd j = t.transpose() * g * t;
    Eigen::MatrixXd j_pose;
    if (!schurComplement(j, 4, &j_pose, method)) {
      // The scatterers are not identifiable from this array's paths: keep its LOS only.
      j_pose.setZero(4, 4);
      for (std::size_t k = 0; k < used.size(); ++k) {
        if (scatterer[k]) continue;
        const Eigen::Index row = kNumPathParameters * static_cast<Eigen::Index>(k);
        const Eigen::Matrix<double, 5, 4> jl = losJacobian(pose, a, bs, layout);
        j_pose += jl.transpose() * g.block<5, 5>(row, row) * jl;
      }
      reflections = 0;
    }
    total += j_pose;
    out.reflection_paths += reflections;
    out.los_paths += static_cast<int>(used.size()) -
                     static_cast<int>(std::count_if(scatterer.begin(), scatterer.end(),
                                                    [](const auto& s) { return s.has_value(); }));
  }
  out.information = total;
  Eigen::MatrixXd covariance;
  if (!inverseInformation(total, &covariance, 1e-12, method)) return out;
  out.valid = true;
  out.x_m = std::sqrt(covariance(0, 0));
  out.y_m = std::sqrt(covariance(1, 1));
  out.position_m = std::sqrt(covariance(0, 0) + covariance(1, 1));
  out.heading_rad = std::sqrt(covariance(2, 2));
  out.clock_s = std::sqrt(covariance(3, 3)) / kSpeedOfLight_mps;
  // Heading known: drop its row and column before inverting.
  Eigen::Matrix3d known;
  const int idx[3] = {0, 1, 3};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) known(i, k) = total(idx[i], idx[k]);
  Eigen::MatrixXd known_cov;
  if (inverseInformation(known, &known_cov, 1e-12, method))
    out.position_known_heading_m = std::sqrt(known_cov(0, 0) + known_cov(1, 1));
  return out;
}

}  // namespace canyon::bounds
