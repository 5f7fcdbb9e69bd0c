#include "tracker/fmomp/OmpReference.h"

#include <algorithm>
#include <cmath>

#include <Eigen/QR>

#include "channel/radio/Ura.h"

namespace canyon::tracker {
namespace {

/// a(v) (x) a(u) of a URA (element c rows + r), conjugated when `conj`.
Eigen::VectorXcd uraSteering(const radio::UraShape& shape, double v, double u, bool conj) {
  const Eigen::VectorXcd av = radio::steeringVector1d(v, shape.columns);
  const Eigen::VectorXcd au = radio::steeringVector1d(u, shape.rows);
  Eigen::VectorXcd a(shape.size());
  for (int c = 0; c < shape.columns; ++c) a.segment(c * shape.rows, shape.rows) = av[c] * au;
  if (conj) a = a.conjugate().eval();
  return a;
}

/// Least squares on the selected columns, residual = y - A x.
Eigen::VectorXcd leastSquares(const Eigen::MatrixXcd& columns, const Eigen::VectorXcd& y,
                              Eigen::VectorXcd* residual) {
  const Eigen::VectorXcd x = columns.colPivHouseholderQr().solve(y);
  *residual = y - columns * x;
  return x;
}

Eigen::VectorXcd stackedMeasurements(const radio::ArrayMeasurements& meas) {
  return Eigen::Map<const Eigen::VectorXcd>(meas.y_whitened.data(), meas.y_whitened.size());
}

}  // namespace

Eigen::MatrixXcd explicitMeasurementMatrix(const radio::ArrayMeasurements& meas,
                                           const Eigen::MatrixXcd& delayed_pilots,
                                           double sqrt_tx_power) {
  const int num_pairs = meas.num_measurements;
  const int ns = meas.num_streams;
  const int nq = meas.num_pilots;
  const Eigen::Index nt = meas.precoders.rows();
  const Eigen::Index nr = meas.combiners_whitened.rows();
  const Eigen::Index nd = delayed_pilots.rows() / ns;
  Eigen::MatrixXcd upsilon(static_cast<Eigen::Index>(num_pairs) * nq * ns, nd * nt * nr);
  Eigen::MatrixXcd b(nd * nt, nq);
  for (int m = 0; m < num_pairs; ++m) {
    // B_m = (I_{N_d} (x) F_m) sqrt(P_t) S, (N_d N_t) x Q.
    for (Eigen::Index d = 0; d < nd; ++d) {
      b.middleRows(d * nt, nt) =
          sqrt_tx_power * meas.precoder(m) * delayed_pilots.middleRows(d * ns, ns);
    }
    // Upsilon_m = B_m^T (x) breve W_m^H.
    const Eigen::MatrixXcd wh = meas.combinerWhitened(m).adjoint();
    const Eigen::Index row0 = static_cast<Eigen::Index>(m) * nq * ns;
    for (int q = 0; q < nq; ++q) {
      for (Eigen::Index col = 0; col < nd * nt; ++col) {
        upsilon.block(row0 + q * ns, col * nr, ns, nr) = b(col, q) * wh;
      }
    }
  }
  return upsilon;
}

Eigen::VectorXcd explicitDictionaryColumn(const FMomp& dictionaries, const Support& j) {
  const FMompGrid& grid = dictionaries.grid();
  Eigen::VectorXd p(dictionaries.numTaps());
  dictionaries.delayAtom(j[kDelay], p);
  const Eigen::VectorXcd at_conj =
      uraSteering(dictionaries.bsShape(), grid.spatialFrequency(j[kAodAz]),
                  grid.spatialFrequency(j[kAodEl]), true);
  const Eigen::VectorXcd ar = uraSteering(dictionaries.egoShape(), grid.spatialFrequency(j[kAoaAz]),
                                          grid.spatialFrequency(j[kAoaEl]), false);
  const Eigen::Index nt = at_conj.size();
  const Eigen::Index nr = ar.size();
  Eigen::VectorXcd psi(p.size() * nt * nr);
  for (Eigen::Index d = 0; d < p.size(); ++d) {
    for (Eigen::Index t = 0; t < nt; ++t) {
      psi.segment((d * nt + t) * nr, nr) = (p[d] * at_conj[t]) * ar;
    }
  }
  return psi;
}

OmpReference::OmpReference(const FMomp& dictionaries, const Support& lo, const Support& hi)
    : dictionaries_(dictionaries) {
  Support j = lo;
  while (true) {
    atoms_.push_back(j);
    int k = kNumDims - 1;
    while (k >= 0 && j[k] == hi[k]) {
      j[k] = lo[k];
      --k;
    }
    if (k < 0) break;
    ++j[k];
  }
}

ReferenceEstimate OmpReference::estimate(const radio::ArrayMeasurements& meas,
                                         const Eigen::MatrixXcd& delayed_pilots,
                                         double sqrt_tx_power, int num_paths) {
  const Eigen::MatrixXcd upsilon = explicitMeasurementMatrix(meas, delayed_pilots, sqrt_tx_power);
  // Upsilon Psi, formed explicitly in blocks of dictionary columns.
  const Eigen::Index num_atoms = numAtoms();
  Eigen::MatrixXcd a(upsilon.rows(), num_atoms);
  const Eigen::Index block = 256;
  Eigen::MatrixXcd psi(upsilon.cols(), block);
  for (Eigen::Index start = 0; start < num_atoms; start += block) {
    const Eigen::Index count = std::min(block, num_atoms - start);
    for (Eigen::Index i = 0; i < count; ++i) {
      psi.col(i) = explicitDictionaryColumn(dictionaries_, atoms_[start + i]);
    }
    a.middleCols(start, count).noalias() = upsilon * psi.leftCols(count);
  }
  const Eigen::VectorXd norms = a.colwise().norm().transpose();
  const Eigen::VectorXcd y = stackedMeasurements(meas);
  Eigen::VectorXcd residual = y;
  ReferenceEstimate out;
  std::vector<Eigen::Index> chosen;
  Eigen::MatrixXcd selected(y.size(), 0);
  for (int n = 0; n < num_paths; ++n) {
    const Eigen::VectorXd corr = (a.adjoint() * residual).cwiseAbs().cwiseQuotient(norms);
    Eigen::Index best = -1;
    for (Eigen::Index i = 0; i < num_atoms; ++i) {
      if (std::find(chosen.begin(), chosen.end(), i) != chosen.end()) continue;
      if (best < 0 || corr[i] > corr[best]) best = i;
    }
    chosen.push_back(best);
    out.supports.push_back(atoms_[best]);
    selected.conservativeResize(Eigen::NoChange, selected.cols() + 1);
    selected.rightCols(1) = a.col(best);
    out.gains = leastSquares(selected, y, &residual);
  }
  return out;
}

ReferenceEstimate MompReference::estimate(const radio::ArrayMeasurements& meas,
                                          const Eigen::MatrixXcd& delayed_pilots,
                                          double sqrt_tx_power, const std::vector<Support>& priors,
                                          int delay_neighbours, int angle_neighbours,
                                          int num_iterations) {
  const FMompGrid& grid = dictionaries_.grid();
  const Eigen::MatrixXcd upsilon = explicitMeasurementMatrix(meas, delayed_pilots, sqrt_tx_power);
  const Eigen::VectorXcd y = stackedMeasurements(meas);
  Eigen::VectorXcd residual = y;
  ReferenceEstimate out;
  Eigen::MatrixXcd selected(y.size(), 0);
  for (const Support& prior : priors) {
    const Support centre = grid.clamp(prior);
    Support j = centre;
    for (int round = 0; round < num_iterations; ++round) {
      for (int k = 0; k < kNumDims; ++k) {
        const int g = k == kDelay ? delay_neighbours : angle_neighbours;
        double best_value = -1.0;
        int best_index = j[k];
        for (int i = -g; i <= g; ++i) {
          Support c = j;
          c[k] = centre[k] + i;
          if (c[k] < grid.lo(k) || c[k] > grid.hi(k)) continue;
          if (std::find(out.supports.begin(), out.supports.end(), c) != out.supports.end())
            continue;
          const Eigen::VectorXcd column = upsilon * explicitDictionaryColumn(dictionaries_, c);
          const double norm = column.norm();
          const double value = norm > 0.0 ? std::abs(column.dot(residual)) / norm : 0.0;
          if (value > best_value) {
            best_value = value;
            best_index = c[k];
          }
        }
        j[k] = best_index;
      }
    }
    out.supports.push_back(j);
    selected.conservativeResize(Eigen::NoChange, selected.cols() + 1);
    selected.rightCols(1) = upsilon * explicitDictionaryColumn(dictionaries_, j);
    out.gains = leastSquares(selected, y, &residual);
  }
  return out;
}

ComplexityCounts tableIComplexity(const ComplexitySizes& s) {
  const double base = static_cast<double>(s.num_paths) * s.num_streams * s.num_pilots;
  double prod_s = 1.0;
  double prod_a = 1.0;
  double sum_a = 0.0;
  for (int k = 0; k < kNumDims; ++k) {
    prod_s *= s.measurement_sizes[k];
    prod_a *= s.atoms[k];
    sum_a += s.atoms[k];
  }
  const Support& n = s.measurement_sizes;
  ComplexityCounts c;
  c.omp = base * prod_s * prod_a;
  c.momp = base * s.num_iterations * sum_a * prod_s;
  c.fmomp = base * s.num_iterations * sum_a *
            (static_cast<double>(n[kDelay]) + static_cast<double>(n[kAodAz]) * n[kAodEl] +
             static_cast<double>(n[kAoaAz]) * n[kAoaEl]);
  return c;
}

}  // namespace canyon::tracker
