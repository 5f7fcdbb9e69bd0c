#include "channel/bounds/PoseMisspecifiedBound.h"

#include <cmath>
#include <optional>
#include <vector>

#include <Eigen/Dense>

#include "channel/bounds/FisherAlgebra.h"
#include "channel/bounds/PoseFisher.h"
#include "channel/radio/Constants.h"
#include "channel/radio/Ura.h"

namespace canyon::bounds {
namespace {

/// One observed path: its array, its pseudo-true parameters eta0 (pseudo ToA, local angles)
/// and, for a first-order path, the index of its scatterer among the unknowns.
struct Observation {
  int array = 0;
  Vector5d eta;
  int scatterer = -1;  ///< -1: LOS
};

/// phi = [x, y, heading, b, s_1, ..., s_R].
PoseState poseOf(const Eigen::VectorXd& phi) {
  return PoseState{Eigen::Vector2d(phi[0], phi[1]), phi[2], phi[3]};
}

/// Residuals r = eta0 - g(phi) (angles wrapped) and the Jacobian T = dg / dphi.
void residuals(const std::vector<Observation>& obs, const Eigen::VectorXd& phi,
               const radio::BsArray& bs, const radio::EgoArrayLayout& layout, Eigen::VectorXd* r,
               Eigen::MatrixXd* t) {
  const Eigen::Index n = 5 * static_cast<Eigen::Index>(obs.size());
  r->resize(n);
  t->setZero(n, phi.size());
  const PoseState pose = poseOf(phi);
  for (std::size_t k = 0; k < obs.size(); ++k) {
    const Observation& o = obs[k];
    const Eigen::Index row = 5 * static_cast<Eigen::Index>(k);
    Vector5d g;
    if (o.scatterer < 0) {
      g = losParameters(pose, o.array, bs, layout);
      t->block<5, 4>(row, 0) = losJacobian(pose, o.array, bs, layout);
    } else {
      const Eigen::Index col = 4 + 3 * static_cast<Eigen::Index>(o.scatterer);
      const Eigen::Vector3d s = phi.segment<3>(col);
      g = reflectionParameters(pose, s, o.array, bs, layout);
      const Eigen::Matrix<double, 5, 7> j = reflectionJacobian(pose, s, o.array, bs, layout);
      t->block<5, 4>(row, 0) = j.leftCols<4>();
      t->block<5, 3>(row, col) = j.rightCols<3>();
    }
    Vector5d d = o.eta - g;
    for (int i = 1; i < 5; ++i) d[i] = radio::wrapToPi(d[i]);
    r->segment<5>(row) = d;
  }
}

/// The fit of the pose to observed channel parameters: observations, W and C (block diagonal
/// over the arrays), and the truth phi_bar = [p_bar, true scatterers].
struct PoseProblem {
  std::vector<Observation> obs;
  Eigen::MatrixXd w, c;
  Eigen::VectorXd truth;
  int los = 0, reflections = 0;
};

PoseProblem buildProblem(const std::array<ArrayMisspecifiedBound, radio::kNumEgoArrays>& channels,
                         const AlternativePaths* alternatives,
                         const std::array<double, radio::kNumEgoArrays>& window_start_rx_s,
                         const channel::PathSet& paths, const Eigen::Vector2d& center_m,
                         double heading_rad, double clock_error_s, const radio::BsArray& bs,
                         const radio::EgoArrayLayout& layout) {
  PoseProblem out;
  std::vector<Eigen::Vector3d> scatterers;
  std::vector<Eigen::MatrixXd> w_blocks, c_blocks;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const ArrayMisspecifiedBound& ch = channels[static_cast<std::size_t>(a)];
    if (!ch.valid) continue;
    const Eigen::Vector3d r_a = layout.worldPosition(a, center_m, heading_rad);
    const int n = static_cast<int>(ch.pseudo_true.size());
    const auto observed = [&](int k) -> const LocalPath* {
      if (alternatives == nullptr) return &ch.pseudo_true[static_cast<std::size_t>(k)];
      const auto& alt = (*alternatives)[static_cast<std::size_t>(a)];
      if (k >= static_cast<int>(alt.size()) || !alt[static_cast<std::size_t>(k)]) return nullptr;
      return &*alt[static_cast<std::size_t>(k)];
    };
    std::vector<int> used;
    std::vector<std::optional<Eigen::Vector3d>> scatterer;
    for (int k = 0; k < n; ++k) {
      const int t = ch.truth_index[static_cast<std::size_t>(k)];
      if (t < 0 || observed(k) == nullptr) continue;
      const channel::Path& p = paths[static_cast<std::size_t>(a)][static_cast<std::size_t>(t)];
      std::optional<Eigen::Vector3d> s;
      if (p.order == 1) s = singleBounceScatterer(p, r_a, bs);
      if (p.order == 0 || s) {
        used.push_back(k);
        scatterer.push_back(s);
      }
    }
    if (used.empty()) continue;
    // Order: the used paths' geometric parameters, then everything else (nuisance).
    std::vector<int> order;
    std::vector<bool> taken(static_cast<std::size_t>(7 * n), false);
    for (int k : used)
      for (int t = 0; t < kNumPathParameters; ++t) {
        order.push_back(7 * k + t);
        taken[static_cast<std::size_t>(7 * k + t)] = true;
      }
    for (int i = 0; i < 7 * n; ++i)
      if (!taken[static_cast<std::size_t>(i)]) order.push_back(i);
    const Eigen::Index m = static_cast<Eigen::Index>(order.size());
    const int keep = kNumPathParameters * static_cast<int>(used.size());
    Eigen::MatrixXd info(m, m), mcrb(keep, keep);
    for (Eigen::Index i = 0; i < m; ++i)
      for (Eigen::Index j = 0; j < m; ++j)
        info(i, j) =
            ch.information(order[static_cast<std::size_t>(i)], order[static_cast<std::size_t>(j)]);
    for (int i = 0; i < keep; ++i)
      for (int j = 0; j < keep; ++j)
        mcrb(i, j) =
            ch.mcrb(order[static_cast<std::size_t>(i)], order[static_cast<std::size_t>(j)]);
    Eigen::MatrixXd w;
    if (!schurComplement(info, keep, &w) || !mcrb.allFinite()) continue;
    w_blocks.push_back(w);
    c_blocks.push_back(mcrb);
    for (std::size_t u = 0; u < used.size(); ++u) {
      const LocalPath& p = *observed(used[u]);
      Observation o;
      o.array = a;
      o.eta << p.delay_in_window_s + window_start_rx_s[static_cast<std::size_t>(a)],
          p.aoa_local.az_rad, p.aoa_local.el_rad, p.aod_local.az_rad, p.aod_local.el_rad;
      if (scatterer[u]) {
        o.scatterer = static_cast<int>(scatterers.size());
        scatterers.push_back(*scatterer[u]);
        ++out.reflections;
      } else {
        ++out.los;
      }
      out.obs.push_back(o);
    }
  }
  const Eigen::Index nobs = 5 * static_cast<Eigen::Index>(out.obs.size());
  out.w = Eigen::MatrixXd::Zero(nobs, nobs);
  out.c = Eigen::MatrixXd::Zero(nobs, nobs);
  Eigen::Index at = 0;
  for (std::size_t b = 0; b < w_blocks.size(); ++b) {
    const Eigen::Index s = w_blocks[b].rows();
    out.w.block(at, at, s, s) = w_blocks[b];
    out.c.block(at, at, s, s) = c_blocks[b];
    at += s;
  }
  const Eigen::Index np = 4 + 3 * static_cast<Eigen::Index>(scatterers.size());
  out.truth.resize(np);
  out.truth.head<4>() << center_m.x(), center_m.y(), heading_rad, kSpeedOfLight_mps * clock_error_s;
  for (std::size_t s = 0; s < scatterers.size(); ++s)
    out.truth.segment<3>(4 + 3 * static_cast<Eigen::Index>(s)) = scatterers[s];
  return out;
}

/// Gauss-Newton from the truth to argmin (eta - g(phi))^T W (eta - g(phi)); false when
/// T^T W T is singular.
bool solvePose(const PoseProblem& pr, const radio::BsArray& bs, const radio::EgoArrayLayout& layout,
               Eigen::VectorXd* phi, int* iterations) {
  *phi = pr.truth;
  Eigen::VectorXd r;
  Eigen::MatrixXd t, cov;
  for (*iterations = 0; *iterations < 30; ++*iterations) {
    residuals(pr.obs, *phi, bs, layout, &r, &t);
    if (!inverseInformation(t.transpose() * pr.w * t, &cov)) return false;
    const Eigen::VectorXd step = cov * (t.transpose() * pr.w * r);
    *phi += step;
    if (step.head<2>().norm() < 1e-12 && std::abs(step[2]) < 1e-14) {
      ++*iterations;
      break;
    }
  }
  return phi->allFinite();
}

}  // namespace

std::optional<Eigen::Vector4d> mappedPose(
    const std::array<ArrayMisspecifiedBound, radio::kNumEgoArrays>& channels,
    const AlternativePaths& alternatives,
    const std::array<double, radio::kNumEgoArrays>& window_start_rx_s,
    const channel::PathSet& paths, const Eigen::Vector2d& center_m, double heading_rad,
    double clock_error_s, const radio::BsArray& bs, const radio::EgoArrayLayout& layout) {
  const PoseProblem pr = buildProblem(channels, &alternatives, window_start_rx_s, paths, center_m,
                                      heading_rad, clock_error_s, bs, layout);
  if (pr.obs.empty()) return std::nullopt;
  Eigen::VectorXd phi;
  int iterations = 0;
  if (!solvePose(pr, bs, layout, &phi, &iterations)) return std::nullopt;
  return Eigen::Vector4d(phi.head<4>());
}

PoseMisspecifiedBound poseMisspecifiedBound(
    const std::array<ArrayMisspecifiedBound, radio::kNumEgoArrays>& channels,
    const std::array<double, radio::kNumEgoArrays>& window_start_rx_s,
    const channel::PathSet& paths, const Eigen::Vector2d& center_m, double heading_rad,
    double clock_error_s, const radio::BsArray& bs, const radio::EgoArrayLayout& layout) {
  PoseMisspecifiedBound out;
  const PoseProblem pr = buildProblem(channels, nullptr, window_start_rx_s, paths, center_m,
                                      heading_rad, clock_error_s, bs, layout);
  out.los_paths = pr.los;
  out.reflection_paths = pr.reflections;
  if (pr.obs.empty()) return out;
  const std::vector<Observation>& obs = pr.obs;
  const Eigen::MatrixXd& w = pr.w;
  const Eigen::MatrixXd& c = pr.c;
  const Eigen::VectorXd& truth = pr.truth;
  const Eigen::Index np = truth.size();
  Eigen::VectorXd phi, r;
  Eigen::MatrixXd t;
  if (!solvePose(pr, bs, layout, &phi, &out.iterations)) return out;
  out.p0 = phi.head<4>();
  // A_p: the Hessian of the half cost, central differences of its gradient -T^T W r.
  const auto gradient = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd rr;
    Eigen::MatrixXd tt;
    residuals(obs, x, bs, layout, &rr, &tt);
    return Eigen::VectorXd(-(tt.transpose() * w * rr));
  };
  residuals(obs, phi, bs, layout, &r, &t);
  Eigen::MatrixXd a(np, np);
  for (Eigen::Index j = 0; j < np; ++j) {
    const double h = j == 2 ? 1e-8 : 1e-6;  // rad for the heading, m otherwise
    Eigen::VectorXd plus = phi, minus = phi;
    plus[j] += h;
    minus[j] -= h;
    a.col(j) = (gradient(plus) - gradient(minus)) / (2.0 * h);
  }
  a = 0.5 * (a + a.transpose());
  Eigen::MatrixXd a_inv;
  if (!inverseInformation(a, &a_inv)) return out;
  const Eigen::MatrixXd b = t.transpose() * w * c * w * t;
  const Eigen::MatrixXd sandwich = a_inv * b * a_inv;
  out.mcrb = 0.5 * (sandwich.topLeftCorner<4, 4>() + sandwich.topLeftCorner<4, 4>().transpose());
  out.bias = (phi - truth).head<4>();
  out.bias[2] = radio::wrapToPi(out.bias[2]);
  out.lb = out.mcrb + out.bias * out.bias.transpose();
  out.bias_position_m = out.bias.head<2>().norm();
  out.mcrb_position_m = std::sqrt(out.mcrb(0, 0) + out.mcrb(1, 1));
  out.lb_position_m = std::sqrt(out.lb(0, 0) + out.lb(1, 1));
  out.mcrb_heading_rad = std::sqrt(out.mcrb(2, 2));
  out.lb_heading_rad = std::sqrt(out.lb(2, 2));
  out.valid = std::isfinite(out.lb_position_m);
  return out;
}

}  // namespace canyon::bounds
