#include "channel/bounds/FisherAlgebra.h"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace canyon::bounds {
namespace {

/// Margin of the Cholesky path's condition test: its kappa_1 comes from a computed inverse
/// (relative error about n kappa eps), so it decides only well inside the spectral limit.
constexpr double kConditionMargin = 100.0;

double normOne(const Eigen::MatrixXd& a) {
  return a.cwiseAbs().colwise().sum().maxCoeff();
}

/// The spectral test and inverse of a scaled matrix.
bool spectralInverse(const Eigen::MatrixXd& scaled, double relative_tolerance,
                     Eigen::MatrixXd* inverse) {
  const Eigen::Index n = scaled.rows();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
  if (eig.info() != Eigen::Success) return false;
  const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
  if (!(lambda[0] > relative_tolerance * lambda[n - 1])) return false;
  *inverse =
      eig.eigenvectors() * lambda.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  return true;
}

/// The Cholesky inverse of a scaled matrix when it proves the spectral test: the matrix is
/// symmetric, so ||.||_2 <= ||.||_1 for it and its inverse, kappa_2 <= kappa_1, and kappa_1
/// below 1 / relative_tolerance (with the margin) means lambda_min > tolerance * lambda_max.
bool choleskyInverse(const Eigen::MatrixXd& scaled, double relative_tolerance,
                     Eigen::MatrixXd* inverse) {
  const Eigen::LLT<Eigen::MatrixXd> llt(scaled);
  if (llt.info() != Eigen::Success) return false;
  *inverse = llt.solve(Eigen::MatrixXd::Identity(scaled.rows(), scaled.cols()));
  return inverse->allFinite() &&
         normOne(scaled) * normOne(*inverse) * kConditionMargin * relative_tolerance < 1.0;
}

}  // namespace

bool inverseInformation(const Eigen::MatrixXd& information, Eigen::MatrixXd* covariance,
                        double relative_tolerance, FisherInverse method) {
  const Eigen::Index n = information.rows();
  covariance->setConstant(n, n, std::numeric_limits<double>::quiet_NaN());
  if (n == 0) return true;
  const Eigen::VectorXd d = information.diagonal();
  if (!d.allFinite() || (d.array() <= 0.0).any()) return false;
  const Eigen::VectorXd s = d.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd scaled = s.asDiagonal() * information * s.asDiagonal();
  const Eigen::MatrixXd symmetric = 0.5 * (scaled + scaled.transpose());
  Eigen::MatrixXd inv_scaled;
  const bool cholesky = method == FisherInverse::kCholesky &&
                        choleskyInverse(symmetric, relative_tolerance, &inv_scaled);
  if (!cholesky && !spectralInverse(symmetric, relative_tolerance, &inv_scaled)) return false;
  *covariance = s.asDiagonal() * inv_scaled * s.asDiagonal();
  return true;
}

bool schurComplement(const Eigen::MatrixXd& information, int keep, Eigen::MatrixXd* out,
                     FisherInverse method) {
  const Eigen::Index n = information.rows();
  const Eigen::Index nuisance = n - keep;
  *out = information.topLeftCorner(keep, keep);
  if (nuisance == 0) return true;
  Eigen::MatrixXd nn_inv;
  if (!inverseInformation(information.bottomRightCorner(nuisance, nuisance), &nn_inv, 1e-12,
                          method))
    return false;
  const Eigen::MatrixXd kn = information.topRightCorner(keep, nuisance);
  *out -= kn * nn_inv * kn.transpose();
  *out = 0.5 * (*out + out->transpose());
  return true;
}

}  // namespace canyon::bounds
