#include "channel/bounds/MisspecifiedBound.h"

#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "channel/bounds/AssumedChannelModel.h"
#include "channel/bounds/ChannelFisher.h"
#include "channel/bounds/FisherAlgebra.h"
#include "tests/channel/bounds/MisspecifiedFixture.h"

namespace canyon::bounds {
namespace {

using namespace canyon::bounds::testing;
using channel::Path;

/// Moves parameter t (fullInformation's order) of path l by h.
std::vector<LocalPath> perturbed(std::vector<LocalPath> p, int l, int t, double h) {
  LocalPath& q = p[static_cast<std::size_t>(l)];
  switch (t) {
    case kDelay:
      q.delay_in_window_s += h;
      break;
    case kAoaAz:
      q.aoa_local.az_rad += h;
      break;
    case kAoaEl:
      q.aoa_local.el_rad += h;
      break;
    case kAodAz:
      q.aod_local.az_rad += h;
      break;
    case kAodEl:
      q.aod_local.el_rad += h;
      break;
    case 5:
      q.gain += h;
      break;
    default:
      q.gain += std::complex<double>(0.0, h);
  }
  return p;
}

double stepOf(const LocalPath& p, int t) {
  const double steps[7] = {
      1e-13, 1e-6, 1e-6, 1e-6, 1e-6, 1e-3 * std::abs(p.gain), 1e-3 * std::abs(p.gain)};
  return steps[t];
}

Eigen::VectorXcd vecOf(const Eigen::MatrixXcd& m) {
  return Eigen::Map<const Eigen::VectorXcd>(m.data(), m.size());
}

struct Scene {
  radio::RadioOptions radio = quietRadio();
  radio::MeasurementSynthesizer synth{radio};
  std::vector<Path> paths;
  radio::Measurements m;
  explicit Scene(std::vector<Path> p, int pairs = 8) : paths(std::move(p)) {
    m = synthesize(synth, paths, beamsAt(paths, synth.bs(), synth.layout(), pairs));
  }
};

TEST(AssumedChannelModel, MeanAndJacobianMatchTheSynthesizerAndFiniteDifferences) {
  Scene s(twoPaths());
  const std::vector<LocalPath> lp = local(s.paths, s.synth);
  AssumedChannelModel model(s.radio);
  model.evaluate(lp, s.m.arrays[0], s.m);
  const Eigen::MatrixXcd& y = s.m.arrays[0].y_whitened;
  EXPECT_LT((model.mean() - y).norm(), 1e-10 * y.norm());
  const Eigen::MatrixXcd d = model.jacobian();
  for (int k = 0; k < d.cols(); ++k) {
    const int l = k / 7, t = k % 7;
    const double h = stepOf(lp[static_cast<std::size_t>(l)], t);
    AssumedChannelModel plus(s.radio), minus(s.radio);
    plus.evaluate(perturbed(lp, l, t, h), s.m.arrays[0], s.m);
    minus.evaluate(perturbed(lp, l, t, -h), s.m.arrays[0], s.m);
    const Eigen::VectorXcd fd = vecOf(plus.mean() - minus.mean()) / (2.0 * h);
    EXPECT_LT((d.col(k) - fd).norm(), 1e-5 * fd.norm()) << "parameter " << k;
  }
  // The Gram of the explicit derivatives is the classic Fisher information.
  const ChannelFisher fisher(s.radio);
  const Eigen::MatrixXd j = fisher.fullInformation(lp, s.m.arrays[0], s.m);
  const Eigen::MatrixXd jd = (2.0 / s.m.noise_variance_w) * (d.adjoint() * d).real();
  const Eigen::VectorXd sc = j.diagonal().cwiseSqrt().cwiseInverse();
  EXPECT_LT((sc.asDiagonal() * (jd - j) * sc.asDiagonal()).cwiseAbs().maxCoeff(), 1e-9);
  // gradient(e) = Re{D^H e} for any e.
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  Eigen::MatrixXcd e(y.rows(), y.cols());
  for (Eigen::Index i = 0; i < e.size(); ++i) e.data()[i] = {n01(rng), n01(rng)};
  e *= y.norm() / e.norm();
  const Eigen::VectorXd g = model.gradient(e);
  const Eigen::VectorXd g_explicit = (d.adjoint() * vecOf(e)).real();
  for (int k = 0; k < g.size(); ++k)
    EXPECT_NEAR(g[k], g_explicit[k], 1e-9 * d.col(k).norm() * e.norm()) << k;
  // basisProjection and basisGram against the explicit gain columns (d mu / d Re alpha).
  const Eigen::VectorXcd proj = model.basisProjection(e);
  const Eigen::MatrixXcd gram = model.basisGram();
  for (int k = 0; k < 2; ++k) {
    const Eigen::VectorXcd bk = d.col(7 * k + 5) / s.m.sqrt_tx_power;
    EXPECT_LT(std::abs(proj[k] - bk.dot(vecOf(e))), 1e-9 * bk.norm() * e.norm());
    for (int l = 0; l < 2; ++l) {
      const Eigen::VectorXcd bl = d.col(7 * l + 5) / s.m.sqrt_tx_power;
      EXPECT_LT(std::abs(gram(k, l) - bk.dot(bl)), 1e-9 * bk.norm() * bl.norm());
    }
  }
}

// Re{e^H d2mu / dtheta_i dtheta_j} is the derivative of Re{e^H d mu / dtheta_i} (e fixed).
TEST(AssumedChannelModel, CurvatureMatchesFiniteDifferencesOfTheGradient) {
  Scene s(twoPaths());
  const std::vector<LocalPath> lp = local(s.paths, s.synth);
  AssumedChannelModel model(s.radio);
  model.evaluate(lp, s.m.arrays[0], s.m);
  const Eigen::MatrixXcd& y = s.m.arrays[0].y_whitened;
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  Eigen::MatrixXcd e(y.rows(), y.cols());
  for (Eigen::Index i = 0; i < e.size(); ++i) e.data()[i] = {n01(rng), n01(rng)};
  e = y + 0.3 * (y.norm() / e.norm()) * e;
  const Eigen::MatrixXd h = model.curvature(e);
  ASSERT_EQ(h.rows(), 14);
  EXPECT_LT((h - h.transpose()).cwiseAbs().maxCoeff(), 1e-12 * h.cwiseAbs().maxCoeff());
  for (int k = 0; k < 14; ++k) {
    const int l = k / 7, t = k % 7;
    const double step = stepOf(lp[static_cast<std::size_t>(l)], t);
    AssumedChannelModel plus(s.radio), minus(s.radio);
    plus.evaluate(perturbed(lp, l, t, step), s.m.arrays[0], s.m);
    minus.evaluate(perturbed(lp, l, t, -step), s.m.arrays[0], s.m);
    const Eigen::VectorXd fd = (plus.gradient(e) - minus.gradient(e)) / (2.0 * step);
    for (int i = 0; i < 14; ++i) {
      // Scale of entry (i, k): |e| times the second derivative's size ~ |d_i| |d_k| / |mu|.
      const double tol = 1e-5 * std::sqrt(std::abs(h(i, i) * h(k, k))) + 1e-9 * fd.norm();
      EXPECT_NEAR(h(i, k), fd[i], tol) << "entry " << i << ", " << k;
    }
  }
}

// Matched truth: exactly N_est paths, the model is right: theta0 = theta_bar, eps = 0,
// A = -J, B = J, so LB = MCRB = CRB.
TEST(MisspecifiedBound, MatchedTruthGivesTheCrb) {
  Scene s(twoPaths());
  const std::vector<LocalPath> lp = local(s.paths, s.synth);
  MisspecifiedBoundOptions o;
  o.num_paths = 2;
  const MisspecifiedBoundCalculator calc(s.radio, o);
  // Also started from a perturbed set (as F-MOMP's grid would give): it must converge back.
  std::vector<LocalPath> start = lp;
  start[0].delay_in_window_s += 0.05e-9;
  start[1].aoa_local.az_rad += 0.01;
  const ArrayMisspecifiedBound b = calc.compute(lp, {start}, s.m.arrays[0], s.m);
  ASSERT_TRUE(b.valid);
  const ChannelFisher fisher(s.radio);
  const ArrayChannelFisher crb = fisher.compute(lp, s.m.arrays[0], s.m);
  ASSERT_EQ(b.start_costs.size(), 2u);
  EXPECT_LT(b.model_error_snr, 1e-12 * b.truth_energy_snr);
  for (int k = 0; k < 2; ++k) {
    const int t = b.truth_index[static_cast<std::size_t>(k)];
    ASSERT_GE(t, 0);
    const PathBound& c = crb.bounds[static_cast<std::size_t>(t)];
    ASSERT_TRUE(c.valid);
    const Vector5d& bias = b.bias[static_cast<std::size_t>(k)];
    EXPECT_LT(std::abs(bias[kDelay]), 1e-3 * c.delay_s);
    EXPECT_LT(std::abs(bias[kAoaAz]), 1e-3 * c.aoa_az_rad);
    EXPECT_LT(std::abs(bias[kAodEl]), 1e-3 * c.aod_el_rad);
    const PathBound& m = b.mcrb_sd[static_cast<std::size_t>(k)];
    const PathBound& l = b.lb_sd[static_cast<std::size_t>(k)];
    for (auto field : {&PathBound::delay_s, &PathBound::aoa_az_rad, &PathBound::aoa_el_rad,
                       &PathBound::aod_az_rad, &PathBound::aod_el_rad}) {
      EXPECT_NEAR(m.*field / c.*field, 1.0, 1e-5);
      EXPECT_NEAR(l.*field / c.*field, 1.0, 1e-5);
    }
  }
}

/// A strong path and, when rho > 0, an omitted weak copy at the same angles delayed by
/// `separation_s` with amplitude ratio rho and phase phi; the model has one path.
struct OmittedPath {
  double bias_delay_s = 0.0, bias_aoa_az_rad = 0.0;
  double step_delay_s = 0.0, step_aoa_az_rad = 0.0;  ///< one Gauss-Newton step from the truth
  double mcrb_delay_s = 0.0;
  ArrayMisspecifiedBound bound;
};

OmittedPath omitted(double rho, double phi, double separation_s, double noise_scale = 1.0,
                    double tx_scale = 1.0) {
  const Path strong = path(2e-6, 0.3, 103.3e-9, 0.35, 0.08, 0.4, -0.12);
  Path weak = strong;
  weak.gain = strong.gain * std::polar(rho, phi);
  weak.delay_s += separation_s;
  weak.aoa_az_rad += 0.002;  // not exactly on top in angle either
  Scene s({strong, weak});
  s.m.noise_variance_w *= noise_scale;
  s.m.sqrt_tx_power *= tx_scale;
  const std::vector<LocalPath> truth = local(s.paths, s.synth);
  MisspecifiedBoundOptions o;
  o.num_paths = 1;
  const MisspecifiedBoundCalculator calc(s.radio, o);
  OmittedPath out;
  out.bound = calc.compute(truth, {}, s.m.arrays[0], s.m);
  EXPECT_TRUE(out.bound.valid);
  EXPECT_EQ(out.bound.truth_index[0], 0);
  out.bias_delay_s = out.bound.bias[0][kDelay];
  out.bias_aoa_az_rad = out.bound.bias[0][kAoaAz];
  out.mcrb_delay_s = out.bound.mcrb_sd[0].delay_s;
  // One Gauss-Newton step from theta_bar: J(theta_bar)^{-1} (2 / sigma^2) Re{D^H eps_bar},
  // eps_bar = mu_bar - mu(theta_bar) the omitted path's measurement.
  AssumedChannelModel model(s.radio);
  model.evaluate({truth[1]}, s.m.arrays[0], s.m);
  const Eigen::MatrixXcd eps = model.mean();
  model.evaluate({truth[0]}, s.m.arrays[0], s.m);
  const ChannelFisher fisher(s.radio);
  const Eigen::MatrixXd j = fisher.fullInformation({truth[0]}, s.m.arrays[0], s.m);
  Eigen::MatrixXd cov;
  EXPECT_TRUE(inverseInformation(j, &cov));
  const Eigen::VectorXd step = cov * ((2.0 / s.m.noise_variance_w) * model.gradient(eps));
  out.step_delay_s = step[kDelay];
  out.step_aoa_az_rad = step[kAoaAz];
  return out;
}

TEST(MisspecifiedBound, StationarityAndBEqualsTheFisherInformationAtTheta0) {
  const OmittedPath o = omitted(0.1, 0.7, 0.3e-9);
  const ArrayMisspecifiedBound& b = o.bound;
  ASSERT_TRUE(b.valid);
  EXPECT_GT(b.model_error_snr, 1.0);  // a real mismatch
  EXPECT_LT(b.stationarity, 1e-6);
  const Eigen::VectorXd sc = b.information.diagonal().cwiseSqrt().cwiseInverse();
  EXPECT_LT((sc.asDiagonal() * (b.b - b.information) * sc.asDiagonal()).cwiseAbs().maxCoeff(),
            1e-9);
  // A differs from -J by the curvature term of the mismatch.
  EXPECT_GT((sc.asDiagonal() * (b.a + b.information) * sc.asDiagonal()).cwiseAbs().maxCoeff(),
            1e-4);
}

TEST(MisspecifiedBound, OmittedWeakPathBiasIsOneGaussNewtonStep) {
  const OmittedPath o = omitted(0.01, 0.7, 0.3e-9);
  ASSERT_NE(o.step_delay_s, 0.0);
  EXPECT_NEAR(o.bias_delay_s / o.step_delay_s, 1.0, 0.02);
  EXPECT_NEAR(o.bias_aoa_az_rad / o.step_aoa_az_rad, 1.0, 0.02);
  // Linear in rho.
  const OmittedPath twice = omitted(0.02, 0.7, 0.3e-9);
  EXPECT_NEAR(twice.bias_delay_s / o.bias_delay_s, 2.0, 0.04);
  // The delay bias goes with cos(phi): for an unresolved pair it is the centroid shift
  // rho * separation * cos(phi). (The pilots' delayed cross-correlations make <b', b_sep>
  // slightly complex: a sin(phi) part of 5 % of the cos(phi) part remains.)
  const OmittedPath zero = omitted(0.01, 0.0, 0.3e-9);
  for (double phi : {0.7, 1.2, kPi / 2, 2.5, kPi}) {
    const OmittedPath p = omitted(0.01, phi, 0.3e-9);
    EXPECT_NEAR(p.bias_delay_s / zero.bias_delay_s, std::cos(phi), 0.06) << "phi " << phi;
  }
  const OmittedPath close = omitted(0.01, 0.0, 0.05e-9);
  EXPECT_NEAR(close.bias_delay_s / (0.01 * 0.05e-9), 1.0, 0.05);
  // It does not depend on sigma^2 (theta0 does not); the MCRB does, linearly.
  const OmittedPath noisy = omitted(0.01, 0.7, 0.3e-9, 4.0);
  EXPECT_NEAR(noisy.bias_delay_s / o.bias_delay_s, 1.0, 1e-6);
  EXPECT_NEAR(noisy.mcrb_delay_s / o.mcrb_delay_s, 2.0, 1e-3);
  // Once resolved (beyond about 1 ns, the pulse's width) the bias falls below 15 % of the
  // centroid shift (0.4 at 1 ns; the raised cosine's and the pilots' sidelobes keep a rest).
  for (double sep : {1.5e-9, 2e-9, 3e-9, 5e-9}) {
    const OmittedPath far = omitted(0.01, 0.0, sep);
    EXPECT_LT(std::abs(far.bias_delay_s), 0.15 * 0.01 * sep) << "separation " << sep;
  }
}

TEST(MisspecifiedBound, UnmeasuredArrayOrNoTruthGivesNoBound) {
  Scene s(twoPaths());
  const MisspecifiedBoundCalculator calc(s.radio);
  EXPECT_FALSE(calc.compute({}, {}, s.m.arrays[0], s.m).valid);
  EXPECT_FALSE(calc.compute(local(s.paths, s.synth), {}, s.m.arrays[1], s.m).valid);
  MisspecifiedBoundOptions bad;
  bad.num_paths = 0;
  EXPECT_THROW(MisspecifiedBoundCalculator(s.radio, bad), std::invalid_argument);
}

}  // namespace
}  // namespace canyon::bounds
