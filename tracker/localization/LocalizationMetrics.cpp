#include "tracker/localization/LocalizationMetrics.h"
#include "tracker/common/Statistics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include <Eigen/Cholesky>

namespace canyon::tracker {

ErrorStatistics errorStatistics(const std::vector<double>& errors) {
  ErrorStatistics s;
  s.count = static_cast<int>(errors.size());
  if (errors.empty()) return s;
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  s.p50 = percentileOfSorted(sorted, 50.0);
  s.p80 = percentileOfSorted(sorted, 80.0);
  s.p95 = percentileOfSorted(sorted, 95.0);
  double sum = 0.0;
  for (double e : errors) sum += e;
  s.mean = sum / static_cast<double>(errors.size());
  return s;
}

void PositionErrorRecorder::add(std::string_view estimator, const Eigen::Vector2d& estimate,
                                const Eigen::Vector2d& truth) {
  auto it = entries_.find(estimator);
  if (it == entries_.end()) it = entries_.emplace(std::string(estimator), Entry{}).first;
  if (!estimate.allFinite()) {
    ++it->second.no_fix;
    return;
  }
  it->second.errors.push_back((estimate - truth).norm());
}

void PositionErrorRecorder::addNoFix(std::string_view estimator) {
  auto it = entries_.find(estimator);
  if (it == entries_.end()) it = entries_.emplace(std::string(estimator), Entry{}).first;
  ++it->second.no_fix;
}

std::vector<std::string> PositionErrorRecorder::estimators() const {
  std::vector<std::string> names;
  for (const auto& [name, entry] : entries_) names.push_back(name);
  return names;
}

const std::vector<double>& PositionErrorRecorder::errors(std::string_view estimator) const {
  static const std::vector<double> kEmpty;
  const auto it = entries_.find(estimator);
  return it == entries_.end() ? kEmpty : it->second.errors;
}

ErrorStatistics PositionErrorRecorder::statistics(std::string_view estimator) const {
  return errorStatistics(errors(estimator));
}

int PositionErrorRecorder::noFixCount(std::string_view estimator) const {
  const auto it = entries_.find(estimator);
  return it == entries_.end() ? 0 : it->second.no_fix;
}

void PositionErrorRecorder::writeCsv(std::ostream& os) const {
  os << "estimator,error_m\n";
  char buf[64];
  for (const auto& [name, entry] : entries_) {
    for (double e : entry.errors) {
      std::snprintf(buf, sizeof(buf), "%.9g", e);
      os << name << ',' << buf << '\n';
    }
  }
}

bool PositionErrorRecorder::writeCsvFile(const std::string& path, std::string* error) const {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) {
      if (error != nullptr) *error = "cannot open " + tmp + " for writing";
      return false;
    }
    writeCsv(f);
    f.flush();
    if (!f) {
      if (error != nullptr) *error = "write to " + tmp + " failed";
      f.close();
      std::remove(tmp.c_str());
      return false;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    if (error != nullptr) *error = "cannot rename " + tmp + " to " + path;
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

// P(a, x) by its series for x < a + 1 and by the continued fraction of Q = 1 - P otherwise.
double regularizedGammaP(double a, double x) {
  if (!(a > 0.0) || !(x >= 0.0)) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0.0) return 0.0;
  const double log_prefactor = a * std::log(x) - x - std::lgamma(a);
  constexpr int kMaxIter = 1000;
  constexpr double kEps = 1e-15;
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term, ap = a;
    for (int n = 0; n < kMaxIter; ++n) {
      ap += 1.0;
      term *= x / ap;
      sum += term;
      if (std::abs(term) < std::abs(sum) * kEps) break;
    }
    return std::clamp(sum * std::exp(log_prefactor), 0.0, 1.0);
  }
  // Modified Lentz for Q(a, x) = e^{-x} x^a / Gamma(a) * 1 / (x + 1 - a - 1 (1 - a) / (x + 3 - a -
  // ...))
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int i = 1; i < kMaxIter; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < kEps) break;
  }
  return std::clamp(1.0 - std::exp(log_prefactor) * h, 0.0, 1.0);
}

double chiSquareCdf(double x, int dof) {
  if (dof < 1) return std::numeric_limits<double>::quiet_NaN();
  if (x <= 0.0) return 0.0;
  return regularizedGammaP(0.5 * dof, 0.5 * x);
}

double chiSquareQuantile(double p, int dof) {
  if (dof < 1 || !(p > 0.0 && p < 1.0)) return std::numeric_limits<double>::quiet_NaN();
  double lo = 0.0, hi = std::max(1.0, static_cast<double>(dof));
  while (chiSquareCdf(hi, dof) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (chiSquareCdf(mid, dof) < p)
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

double normalizedEstimationErrorSquared(const Eigen::VectorXd& error, const Eigen::MatrixXd& p) {
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(p);
  return error.dot(ldlt.solve(error));
}

}  // namespace canyon::tracker
