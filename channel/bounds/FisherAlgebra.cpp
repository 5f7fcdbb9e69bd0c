#include "channel/bounds/FisherAlgebra.h"

#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

namespace canyon::bounds {

bool inverseInformation(const Eigen::MatrixXd& information, Eigen::MatrixXd* covariance,
                        double relative_tolerance) {
  const Eigen::Index n = information.rows();
  covariance->setConstant(n, n, std::numeric_limits<double>::quiet_NaN());
  if (n == 0) return true;
  const Eigen::VectorXd d = information.diagonal();
  if (!d.allFinite() || (d.array() <= 0.0).any()) return false;
  const Eigen::VectorXd s = d.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd scaled = s.asDiagonal() * information * s.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (scaled + scaled.transpose()));
  if (eig.info() != Eigen::Success) return false;
  const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
  if (!(lambda[0] > relative_tolerance * lambda[n - 1])) return false;
  const Eigen::MatrixXd inv_scaled =
      eig.eigenvectors() * lambda.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  *covariance = s.asDiagonal() * inv_scaled * s.asDiagonal();
  return true;
}

bool schurComplement(const Eigen::MatrixXd& information, int keep, Eigen::MatrixXd* out) {
  const Eigen::Index n = information.rows();
  const Eigen::Index nuisance = n - keep;
  *out = information.topLeftCorner(keep, keep);
  if (nuisance == 0) return true;
  Eigen::MatrixXd nn_inv;
  if (!inverseInformation(information.bottomRightCorner(nuisance, nuisance), &nn_inv)) return false;
  const Eigen::MatrixXd kn = information.topRightCorner(keep, nuisance);
  *out -= kn * nn_inv * kn.transpose();
  *out = 0.5 * (*out + out->transpose());
  return true;
}

}  // namespace canyon::bounds
