#include "channel/bounds/FisherAlgebra.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/QR>

#include "channel/bounds/ChannelFisher.h"
#include "channel/bounds/StepBound.h"
#include "channel/radio/BeamPlan.h"
#include "channel/radio/Constants.h"
#include "channel/radio/Ura.h"
#include "channel/synthesis/MeasurementSynthesizer.h"

namespace canyon::bounds {
namespace {

using channel::Path;

/// A step like the default run's (and bench_channel's): 12 paths per array with gains within
/// 21 dB, full-size arrays, M = 40 tracking beams at five of them.
struct Step {
  channel::PathSet paths;
  radio::Measurements measurements;
  Eigen::Vector2d center{100.0, -1.75};
};

Step denseStep(unsigned seed) {
  radio::RadioOptions radio;
  radio.clock_offset_initial_sd_s = 0.0;
  radio.clock_drift_ppm = 0.0;
  const radio::BsArray bs;
  const radio::EgoArrayLayout layout;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Step s;
  std::array<radio::BeamPlan, radio::kNumEgoArrays> plans;
  std::array<radio::ReceiveWindow, radio::kNumEgoArrays> windows;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    std::vector<radio::PathDirections> estimates;
    for (int l = 0; l < 12; ++l) {
      Path p;
      p.gain = std::polar(1e-6 * (0.1 + u(rng)), 2.0 * kPi * u(rng));
      p.delay_s = 60e-9 + 25e-9 * u(rng);
      p.aod_az_rad = kPi / 2.0 + degToRad(-60.0 + 120.0 * u(rng));
      p.aod_el_rad = degToRad(-25.0 + 20.0 * u(rng));
      p.aoa_az_rad = radio::wrapToPi(2.0 * kPi * u(rng));
      p.aoa_el_rad = degToRad(-20.0 + 40.0 * u(rng));
      p.order = l % 3;
      s.paths[a].push_back(p);
      if (l < 5)
        estimates.push_back(
            {radio::bsLocalFromGlobal(bs, {p.aod_az_rad, p.aod_el_rad}),
             radio::egoLocalFromGlobal(layout, a, 0.0, {p.aoa_az_rad, p.aoa_el_rad})});
    }
    plans[a] = radio::BeamPlan::tracking(estimates, 40, radio.num_streams, bs.shape, layout.shape);
    windows[a] = radio::ReceiveWindow::at(58e-9);
  }
  radio::MeasurementSynthesizer synth(radio, bs, layout);
  EXPECT_TRUE(synth.synthesize(s.paths, plans, windows, {0, 0.0, 0.0}, &s.measurements));
  return s;
}

/// max_ij |A_ij - B_ij| / sqrt(B_ii B_jj): the difference in units of the reference's standard
/// deviations (correlation scale).
double scaledDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const Eigen::VectorXd s = b.diagonal().cwiseSqrt().cwiseInverse();
  return (s.asDiagonal() * (a - b) * s.asDiagonal()).cwiseAbs().maxCoeff();
}

double relative(double a, double b) {
  return std::abs(a - b) / std::abs(b);
}

TEST(FisherAlgebra, CholeskyInverseEqualsTheSpectralOneOnRealInformations) {
  const radio::RadioOptions radio;
  const ChannelFisher fisher(radio);
  int checked = 0;
  for (unsigned seed : {3u, 4u}) {
    const Step s = denseStep(seed);
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      const std::vector<LocalPath> local = ChannelFisher::localPaths(
          s.paths[a], a, 0.0, 58e-9, radio::BsArray{}, radio::EgoArrayLayout{});
      const Eigen::MatrixXd j =
          fisher.fullInformation(local, s.measurements.arrays[a], s.measurements);
      Eigen::MatrixXd fast, reference;
      const bool fast_ok = inverseInformation(j, &fast);
      const bool reference_ok = inverseInformation(j, &reference, 1e-12, FisherInverse::kSpectral);
      ASSERT_EQ(fast_ok, reference_ok) << "seed " << seed << " array " << a;
      if (!reference_ok) continue;
      EXPECT_LT(scaledDifference(fast, reference), 1e-8) << "seed " << seed << " array " << a;
      // The gains as nuisance: the Schur complements agree too.
      Eigen::MatrixXd schur_fast, schur_reference;
      const int geo = static_cast<int>(j.rows()) - 2;
      ASSERT_TRUE(schurComplement(j, geo, &schur_fast));
      ASSERT_TRUE(schurComplement(j, geo, &schur_reference, FisherInverse::kSpectral));
      EXPECT_LT(scaledDifference(schur_fast, schur_reference), 1e-10);
      ++checked;
    }
  }
  EXPECT_GE(checked, 4);
}

TEST(FisherAlgebra, SameSingularityDecisionAsTheSpectrumAcrossConditionNumbers) {
  // Q diag(lambda) Q^T with lambda from 1 down to 10^-e: the unit-diagonal scaling moves the
  // condition number, so the decision is compared with the spectral one, not with e.
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  const int n = 30;
  int accepted = 0, rejected = 0;
  for (double e = 6.0; e <= 16.0; e += 0.25) {
    Eigen::MatrixXd r(n, n);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < n; ++k) r(i, k) = g(rng);
    const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(r).householderQ();
    Eigen::VectorXd lambda(n);
    for (int i = 0; i < n; ++i) lambda[i] = std::pow(10.0, -e * i / (n - 1));
    const Eigen::MatrixXd j = q * lambda.asDiagonal() * q.transpose();
    Eigen::MatrixXd fast, reference;
    const bool fast_ok = inverseInformation(j, &fast);
    const bool reference_ok = inverseInformation(j, &reference, 1e-12, FisherInverse::kSpectral);
    EXPECT_EQ(fast_ok, reference_ok) << "10^-" << e;
    (reference_ok ? accepted : rejected) += 1;
    if (fast_ok && reference_ok && e <= 9.0) {
      EXPECT_LT(scaledDifference(fast, reference), 1e-5);
    }
  }
  EXPECT_GT(accepted, 0);
  EXPECT_GT(rejected, 0);
  // A zero direction and a zero diagonal: no bound either way.
  Eigen::MatrixXd rank_deficient = Eigen::MatrixXd::Ones(4, 4);
  Eigen::MatrixXd cov;
  EXPECT_FALSE(inverseInformation(rank_deficient, &cov));
  EXPECT_TRUE(std::isnan(cov(0, 0)));
  Eigen::MatrixXd zero_diagonal = Eigen::MatrixXd::Identity(3, 3);
  zero_diagonal(1, 1) = 0.0;
  EXPECT_FALSE(inverseInformation(zero_diagonal, &cov));
}

TEST(FisherAlgebra, StepBoundWithCholeskyEqualsTheSpectralBound) {
  // The tolerance stated in docs/crlb.md: every bound within 1e-6 relative of the spectral one.
  const radio::RadioOptions radio;
  ChannelFisherOptions spectral;
  spectral.inverse = FisherInverse::kSpectral;
  const StepBoundCalculator fast(radio, radio::BsArray{}, radio::EgoArrayLayout{});
  const StepBoundCalculator reference(radio, radio::BsArray{}, radio::EgoArrayLayout{}, spectral);
  int paths = 0;
  for (unsigned seed : {3u, 4u, 5u}) {
    const Step s = denseStep(seed);
    const StepBound f = fast.compute(s.measurements, s.paths, s.center, 0.0, 0.0);
    const StepBound r = reference.compute(s.measurements, s.paths, s.center, 0.0, 0.0);
    ASSERT_EQ(f.pose.valid, r.pose.valid);
    ASSERT_TRUE(r.pose.valid);
    EXPECT_LT(relative(f.pose.position_m, r.pose.position_m), 1e-6);
    EXPECT_LT(relative(f.pose.heading_rad, r.pose.heading_rad), 1e-6);
    EXPECT_LT(relative(f.pose.clock_s, r.pose.clock_s), 1e-6);
    EXPECT_LT(relative(f.pose.position_known_heading_m, r.pose.position_known_heading_m), 1e-6);
    EXPECT_EQ(f.pose.los_paths, r.pose.los_paths);
    EXPECT_EQ(f.pose.reflection_paths, r.pose.reflection_paths);
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      const ArrayChannelFisher& cf = fast.lastChannels()[a];
      const ArrayChannelFisher& cr = reference.lastChannels()[a];
      ASSERT_EQ(cf.paths, cr.paths);
      for (std::size_t k = 0; k < cr.bounds.size(); ++k) {
        ASSERT_EQ(cf.bounds[k].valid, cr.bounds[k].valid);
        if (!cr.bounds[k].valid) continue;
        EXPECT_LT(relative(cf.bounds[k].delay_s, cr.bounds[k].delay_s), 1e-6);
        EXPECT_LT(relative(cf.bounds[k].aoa_az_rad, cr.bounds[k].aoa_az_rad), 1e-6);
        EXPECT_LT(relative(cf.bounds[k].aoa_el_rad, cr.bounds[k].aoa_el_rad), 1e-6);
        EXPECT_LT(relative(cf.bounds[k].aod_az_rad, cr.bounds[k].aod_az_rad), 1e-6);
        EXPECT_LT(relative(cf.bounds[k].aod_el_rad, cr.bounds[k].aod_el_rad), 1e-6);
        ++paths;
      }
    }
  }
  EXPECT_GE(paths, 24);
}

}  // namespace
}  // namespace canyon::bounds
