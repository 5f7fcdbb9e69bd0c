#pragma once

#include <Eigen/Core>

// The two matrix operations of every bound here: removing nuisance parameters from a Fisher
// information (Schur complement) and inverting what remains into a covariance bound, both on
// the diagonally scaled matrix (the parameters mix seconds, radians and metres).
namespace canyon::bounds {

/// How an information is tested and inverted. Both accept exactly the matrices whose scaled
/// spectrum has lambda_min > relative_tolerance * lambda_max (the Cholesky path decides only
/// where kappa_1 proves it and otherwise asks the spectrum), and their inverses agree to
/// rounding (about kappa eps relative).
enum class FisherInverse {
  kCholesky,  ///< Cholesky, the spectrum only near the limit (default: ~n^3 flops)
  kSpectral,  ///< eigenvectors always (the reference: ~9 n^3 flops)
};

/// J_kk - J_kn J_nn^{-1} J_nk for the leading `keep` parameters of `information` (the others are
/// nuisance). Returns false when J_nn is singular (the nuisance is not identifiable); `out` is
/// then the leading block unchanged.
bool schurComplement(const Eigen::MatrixXd& information, int keep, Eigen::MatrixXd* out,
                     FisherInverse method = FisherInverse::kCholesky);

/// The inverse of a symmetric Fisher information, through its unit-diagonal scaling. Returns
/// false (and NaN) when it is singular: a zero diagonal, or an eigenvalue of the scaled matrix
/// below `relative_tolerance` times the largest.
bool inverseInformation(const Eigen::MatrixXd& information, Eigen::MatrixXd* covariance,
                        double relative_tolerance = 1e-12,
                        FisherInverse method = FisherInverse::kCholesky);

}  // namespace canyon::bounds
