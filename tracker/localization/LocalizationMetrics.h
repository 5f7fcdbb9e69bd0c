#pragma once

#include <map>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

// Position-error statistics per estimator (the summary.json "position_error_m" block) and the
// chi-square helpers the filters' gates and consistency (NEES) checks use. Estimates and truths
// are plain 2-vectors supplied by the caller (the evaluation harness); nothing here knows a
// ground-truth type.
namespace canyon::tracker {

/// p50 / p80 / p95 and mean of a set of errors. Percentiles interpolate linearly between the
/// order statistics (numpy's default 'linear' method). All zero when count == 0.
struct ErrorStatistics {
  int count = 0;
  double p50 = 0.0;
  double p80 = 0.0;
  double p95 = 0.0;
  double mean = 0.0;
};

ErrorStatistics errorStatistics(const std::vector<double>& errors);

/// Collects ||estimate - truth|| per named estimator ("wls", "ekf", "ukf", "vpchat", ...).
class PositionErrorRecorder {
 public:
  /// Records one step's error; non-finite estimates count as a no-fix step instead.
  void add(std::string_view estimator, const Eigen::Vector2d& estimate,
           const Eigen::Vector2d& truth);
  /// Records a step where the estimator had no estimate.
  void addNoFix(std::string_view estimator);

  std::vector<std::string> estimators() const;  ///< sorted names
  const std::vector<double>& errors(std::string_view estimator) const;
  ErrorStatistics statistics(std::string_view estimator) const;
  int noFixCount(std::string_view estimator) const;

  /// CSV with header `estimator,error_m`, one row per recorded error (the input of
  /// scripts/plot_position_cdf.py).
  void writeCsv(std::ostream& os) const;
  /// Writes the CSV to `path` through a temporary file and a rename; false and `error` on
  /// failure (nothing left behind).
  bool writeCsvFile(const std::string& path, std::string* error) const;

 private:
  struct Entry {
    std::vector<double> errors;
    int no_fix = 0;
  };
  std::map<std::string, Entry, std::less<>> entries_;
};

/// Regularized lower incomplete gamma P(a, x), a > 0, x >= 0.
double regularizedGammaP(double a, double x);
/// Chi-square CDF with `dof` degrees of freedom.
double chiSquareCdf(double x, int dof);
/// Chi-square quantile: the x with chiSquareCdf(x, dof) = p, p in (0, 1).
double chiSquareQuantile(double p, int dof);

/// NEES e^T P^{-1} e of an estimation error with covariance P (any size; LDLT solve).
double normalizedEstimationErrorSquared(const Eigen::VectorXd& error, const Eigen::MatrixXd& p);

}  // namespace canyon::tracker
