#pragma once

#include <vector>

#include <Eigen/Core>

#include "channel/radio/Measurements.h"
#include "tracker/fmomp/FMomp.h"
#include "tracker/fmomp/FMompGrid.h"

// Reference estimators for checking F-MOMP on problems small enough to write out (e.g. 4 x 4
// arrays, a few taps), on the same grids as an FMomp instance:
//  - the explicit measurement matrix Upsilon = [Upsilon_1; ...; Upsilon_M] of eq. (meaMat_all),
//      Upsilon_m = ((I_{N_d} (x) F_m) sqrt(P_t) S)^T (x) breve W_m^H  ((Q N_s) x (N_d N_t N_r)),
//  - the explicit dictionary column [Psi]_{:, f_j} = p(t_{j_1}) (x) conj(a_t) (x) a_r
//    (eq. dicMat_all), whose product Upsilon [Psi]_{:, f_j} is F-MOMP's xi_j,
//  - conventional OMP on the explicit Kronecker dictionary of a box of supports,
//  - MOMP without factoring: Algorithm 1's alternating maximisation, each candidate's column
//    computed as the explicit product Upsilon [Psi]_{:, f_j},
// and the operation counts of the paper's Table I.
namespace canyon::tracker {

/// Upsilon stacked over m, (M Q N_s) x (N_d N_t N_r); row (m Q + q) N_s + n matches column
/// m Q + q, row n of ArrayMeasurements::y_whitened. `delayed_pilots` is S of eq. (receive_mat).
Eigen::MatrixXcd explicitMeasurementMatrix(const radio::ArrayMeasurements& measurements,
                                           const Eigen::MatrixXcd& delayed_pilots,
                                           double sqrt_tx_power);

/// [Psi]_{:, f_j} = p(t_{j_1}) (x) conj(a_t(v_{j_2}, u_{j_3})) (x) a_r(v_{j_4}, u_{j_5}), the
/// vec([H_0, ..., H_{N_d-1}]) of a unit-gain path on support j.
Eigen::VectorXcd explicitDictionaryColumn(const FMomp& dictionaries, const Support& j);

struct ReferenceEstimate {
  std::vector<Support> supports;  ///< in selection order
  Eigen::VectorXcd gains;         ///< least-squares gains, same order
};

/// Conventional OMP over the Kronecker dictionary of the box lo..hi (inclusive, every dim):
/// Upsilon Psi is formed explicitly, column by column.
class OmpReference {
 public:
  OmpReference(const FMomp& dictionaries, const Support& lo, const Support& hi);
  /// Number of atoms of the box (prod_k N_k^a).
  Eigen::Index numAtoms() const { return static_cast<Eigen::Index>(atoms_.size()); }
  ReferenceEstimate estimate(const radio::ArrayMeasurements& measurements,
                             const Eigen::MatrixXcd& delayed_pilots, double sqrt_tx_power,
                             int num_paths);

 private:
  const FMomp& dictionaries_;
  std::vector<Support> atoms_;
};

/// MOMP without factoring: from each prior, N_iter rounds of alternating maximisation over
/// reduced dictionaries of 2 g + 1 atoms (g_1 for the delay, g for the angles), every
/// candidate column computed as Upsilon [Psi]_{:, f_j}; least squares after each path.
class MompReference {
 public:
  explicit MompReference(const FMomp& dictionaries) : dictionaries_(dictionaries) {}
  ReferenceEstimate estimate(const radio::ArrayMeasurements& measurements,
                             const Eigen::MatrixXcd& delayed_pilots, double sqrt_tx_power,
                             const std::vector<Support>& priors, int delay_neighbours,
                             int angle_neighbours, int num_iterations);

 private:
  const FMomp& dictionaries_;
};

/// Problem sizes of Table I: N_k^s (measurement dimension sizes N_d, N_t^x, N_t^y, N_r^x,
/// N_r^y) and N_k^a (atoms per dictionary).
struct ComplexitySizes {
  int num_paths = 5;                              ///< N_est
  int num_streams = 4;                            ///< N_s
  int num_pilots = 36;                            ///< Q
  int num_iterations = 4;                         ///< N_iter
  Support measurement_sizes{32, 16, 16, 12, 12};  ///< N_k^s
  Support atoms{17, 17, 17, 17, 17};              ///< N_k^a
};

/// Table I operation counts (the O(.) expressions without constants):
///   OMP:    N_est N_s Q prod_k N_k^s N_k^a,
///   MOMP:   N_est N_s Q N_iter (sum_k N_k^a) prod_k N_k^s,
///   F-MOMP: N_est N_s Q N_iter (sum_k N_k^a) (N_d + N_2^s N_3^s + N_4^s N_5^s).
struct ComplexityCounts {
  double omp = 0.0;
  double momp = 0.0;
  double fmomp = 0.0;
};
ComplexityCounts tableIComplexity(const ComplexitySizes& sizes);

}  // namespace canyon::tracker
