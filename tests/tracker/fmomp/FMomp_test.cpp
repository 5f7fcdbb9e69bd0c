#include "tracker/fmomp/FMomp.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "SmallProblem.h"
#include "channel/Path.h"
#include "channel/radio/BeamPlan.h"
#include "channel/radio/Constants.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/ReceiveWindow.h"
#include "channel/radio/Ura.h"
#include "channel/synthesis/ClockOffset.h"
#include "channel/synthesis/MeasurementSynthesizer.h"
#include "tracker/fmomp/OmpReference.h"

namespace canyon::tracker {
namespace {

using channel::Path;
using radio::BeamPlan;
using radio::Direction;

constexpr double kWindowStart_s = 40e-9;
constexpr int kArray = 0;  // front array, yaw 0: local az = global az at heading 0

/// A true path whose delay and local angles lie exactly on the atoms of support j.
Path pathOnSupport(const FMompGrid& grid, const Support& j, std::complex<double> gain,
                   const radio::BsArray& bs, const radio::EgoArrayLayout& layout) {
  const Direction aod = radio::globalFromBsLocal(bs, grid.aodDirection(j));
  const Direction aoa = radio::globalFromEgoLocal(layout, kArray, 0.0, grid.aoaDirection(j));
  Path p;
  p.gain = gain;
  p.delay_s = kWindowStart_s + grid.delay_s(j[kDelay]);
  p.aod_az_rad = aod.az_rad;
  p.aod_el_rad = aod.el_rad;
  p.aoa_az_rad = aoa.az_rad;
  p.aoa_el_rad = aoa.el_rad;
  return p;
}

/// A true path at an arbitrary (off-grid) delay in the window and local directions.
Path pathAt(double delay_in_window_s, const Direction& aod_local, const Direction& aoa_local,
            std::complex<double> gain, const radio::BsArray& bs,
            const radio::EgoArrayLayout& layout) {
  const Direction aod = radio::globalFromBsLocal(bs, aod_local);
  const Direction aoa = radio::globalFromEgoLocal(layout, kArray, 0.0, aoa_local);
  Path p;
  p.gain = gain;
  p.delay_s = kWindowStart_s + delay_in_window_s;
  p.aod_az_rad = aod.az_rad;
  p.aod_el_rad = aod.el_rad;
  p.aoa_az_rad = aoa.az_rad;
  p.aoa_el_rad = aoa.el_rad;
  return p;
}

/// Measurements of array kArray for `paths` with `plan`, window at kWindowStart_s, no clock
/// error.
radio::Measurements measure(radio::MeasurementSynthesizer* synth, const std::vector<Path>& paths,
                            const BeamPlan& plan, std::int64_t step = 3) {
  synth->setClock(radio::ClockOffset(0.0, 0.0));
  radio::Measurements meas;
  channel::PathSet set;
  set[kArray] = paths;
  std::array<BeamPlan, radio::kNumEgoArrays> plans;
  plans[kArray] = plan;
  std::array<radio::ReceiveWindow, radio::kNumEgoArrays> windows;
  windows.fill(radio::ReceiveWindow::at(kWindowStart_s));
  const bool ok = synth->synthesize(set, plans, windows, {step, 0.0, 0.0}, &meas, nullptr, 1);
  EXPECT_TRUE(ok);
  return meas;
}

BeamPlan trackingPlanFor(const FMompGrid& grid, const std::vector<Support>& supports,
                         const radio::RadioOptions& radio, const radio::UraShape& bs,
                         const radio::UraShape& ego) {
  std::vector<radio::PathDirections> dirs;
  for (const Support& j : supports) dirs.push_back({grid.aodDirection(j), grid.aoaDirection(j)});
  return BeamPlan::tracking(dirs, radio.num_measurements, radio.num_streams, bs, ego);
}

/// The small problem of the reference checks: 4 x 4 arrays, N_s = 2, Q = 8, N_d = 4, M = 6,
/// angle grid 4 deg, g = 2.
using SmallProblem = SmallRadioProblem;

BeamPlan randomPlan(int num_pairs, int num_streams, const radio::UraShape& bs,
                    const radio::UraShape& ego, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::vector<radio::BeamPairDirections> pairs(num_pairs);
  for (radio::BeamPairDirections& pair : pairs) {
    for (int n = 0; n < num_streams; ++n) {
      pair.dod_bs_local.push_back({0.8 * uniform(*rng), -0.3 + 0.25 * uniform(*rng)});
      pair.doa_array_local.push_back({0.8 * uniform(*rng), 0.3 * uniform(*rng)});
    }
  }
  return BeamPlan(pairs, bs, ego);
}

/// The measurements without the beams' Kronecker factors: F-MOMP falls back to the full
/// N_t x (M N_s) and N_r x (M N_s) matrices.
radio::ArrayMeasurements withoutFactors(radio::ArrayMeasurements m) {
  m.precoders_horizontal.resize(0, 0);
  m.precoders_vertical.resize(0, 0);
  m.combiners_horizontal.resize(0, 0);
  m.combiners_vertical.resize(0, 0);
  return m;
}

/// xi_j of `trials` random supports on random-beam measurements of the small problem against
/// the explicit Upsilon [Psi]_{:, f_j}, with (separable tables) or without the Kronecker factors.
void expectXiEqualsExplicitColumn(bool with_factors, std::uint64_t seed, int trials) {
  const SmallProblem sp;
  ASSERT_TRUE(sp.options.IsValid(nullptr));
  radio::MeasurementSynthesizer synth(sp.radio, sp.bs, sp.layout);
  FMomp fmomp(sp.options, sp.radio, sp.bs.shape, sp.layout.shape);
  const FMompGrid& grid = fmomp.grid();
  std::mt19937_64 rng(seed);
  const BeamPlan plan = randomPlan(sp.radio.num_measurements, sp.radio.num_streams, sp.bs.shape,
                                   sp.layout.shape, &rng);
  const radio::Measurements meas = measure(&synth, {}, plan);
  ASSERT_GT(meas.arrays[kArray].precoders_horizontal.size(), 0);
  const radio::ArrayMeasurements m =
      with_factors ? meas.arrays[kArray] : withoutFactors(meas.arrays[kArray]);
  const Eigen::MatrixXcd upsilon =
      explicitMeasurementMatrix(m, meas.delayed_pilots, meas.sqrt_tx_power);
  for (int trial = 0; trial < trials; ++trial) {
    Support j;
    for (int k = 0; k < kNumDims; ++k) {
      std::uniform_int_distribution<int> pick(grid.lo(k), grid.hi(k));
      j[k] = pick(rng);
    }
    Eigen::MatrixXcd xi;
    ASSERT_TRUE(fmomp.xi(m, meas.sqrt_tx_power, j, &xi));
    const Eigen::VectorXcd expected = upsilon * explicitDictionaryColumn(fmomp, j);
    const Eigen::Map<const Eigen::VectorXcd> got(xi.data(), xi.size());
    EXPECT_LT((got - expected).norm(), 1e-12 * expected.norm()) << "trial " << trial;
  }
}

TEST(FMompTest, XiEqualsExplicitUpsilonPsiColumn) {
  expectXiEqualsExplicitColumn(true, 7, 20);
}

TEST(FMompTest, XiWithoutKroneckerFactorsEqualsExplicitColumn) {
  expectXiEqualsExplicitColumn(false, 8, 10);
}

TEST(FMompTest, XiOfAPathReproducesNoiseFreeMeasurements) {
  // One on-grid path of gain alpha: breve Y = alpha xi_j exactly (full-size arrays).
  radio::RadioOptions radio;
  radio.add_noise = false;
  const radio::BsArray bs;
  const radio::EgoArrayLayout layout;
  radio::MeasurementSynthesizer synth(radio, bs, layout);
  FMomp fmomp(FMompOptions{}, radio);
  const Support j{13, 40, -30, -25, 44};
  const std::complex<double> alpha = std::polar(3e-6, 0.7);
  const BeamPlan plan = trackingPlanFor(fmomp.grid(), {j}, radio, bs.shape, layout.shape);
  const radio::Measurements meas =
      measure(&synth, {pathOnSupport(fmomp.grid(), j, alpha, bs, layout)}, plan);
  Eigen::MatrixXcd xi;
  ASSERT_TRUE(fmomp.xi(meas.arrays[kArray], meas.sqrt_tx_power, j, &xi));
  const Eigen::MatrixXcd& y = meas.arrays[kArray].y_whitened;
  EXPECT_LT((alpha * xi - y).norm(), 1e-9 * y.norm());
}

struct MultiPathCase {
  std::vector<Support> supports;
  std::vector<std::complex<double>> gains;
};

MultiPathCase fivePaths() {
  MultiPathCase c;
  c.supports = {{12, -120, -40, 80, 40},
                {30, 60, -60, -100, -50},
                {52, 150, -20, 200, 20},
                {75, -20, -90, -220, -80},
                {101, 230, -30, 10, 100}};
  c.gains = {std::polar(2e-5, 0.3), std::polar(1.2e-5, -1.1), std::polar(8e-6, 2.0),
             std::polar(5e-6, -2.5), std::polar(3e-6, 1.4)};
  return c;
}

TEST(FMompTest, NoiseFreeOnGridPathsRecoveredExactly) {
  radio::RadioOptions radio;
  radio.add_noise = false;
  const radio::BsArray bs;
  const radio::EgoArrayLayout layout;
  radio::MeasurementSynthesizer synth(radio, bs, layout);
  FMomp fmomp(FMompOptions{}, radio);
  const FMompGrid& grid = fmomp.grid();
  std::mt19937_64 rng(11);
  for (int num_paths = 1; num_paths <= 5; ++num_paths) {
    MultiPathCase c = fivePaths();
    c.supports.resize(num_paths);
    c.gains.resize(num_paths);
    std::vector<Path> paths;
    for (int l = 0; l < num_paths; ++l)
      paths.push_back(pathOnSupport(grid, c.supports[l], c.gains[l], bs, layout));
    const BeamPlan plan = trackingPlanFor(grid, c.supports, radio, bs.shape, layout.shape);
    const radio::Measurements meas = measure(&synth, paths, plan);
    // Priors: the true supports moved by up to +-4 grid steps in every dimension.
    std::uniform_int_distribution<int> offset(-4, 4);
    std::vector<PathPrior> priors(num_paths);
    for (int l = 0; l < num_paths; ++l) {
      priors[l].valid = true;
      for (int k = 0; k < kNumDims; ++k) priors[l].support[k] = c.supports[l][k] + offset(rng);
    }
    ArrayChannelEstimate est;
    const FMompStatus status = fmomp.estimate(meas.arrays[kArray], meas.sqrt_tx_power,
                                              meas.noise_variance_w, priors, &est);
    EXPECT_EQ(status, FMompStatus::kOk);
    EXPECT_EQ(est.num_detected, num_paths);
    for (int l = 0; l < num_paths; ++l) {
      const auto it = std::find_if(est.paths.begin(), est.paths.end(), [&](const PathEstimate& p) {
        return p.support == c.supports[l];
      });
      ASSERT_NE(it, est.paths.end()) << num_paths << " paths: path " << l << " not recovered";
      EXPECT_LT(std::abs(it->gain - c.gains[l]), 1e-6 * std::abs(c.gains[l]))
          << num_paths << " paths: path " << l;
      // The sub-grid vertex of an on-grid path: the paths not yet subtracted when its slot's
      // delay was swept tilt the parabola, by up to 0.15 steps here (FMompOptions.h).
      EXPECT_NEAR(it->delay_rx_s, kWindowStart_s + grid.delay_s(c.supports[l][kDelay]),
                  0.2 * grid.delayStep_s());
    }
  }
}

TEST(FMompTest, OffGridPathsAtHighSnrWithinHalfAGridStep) {
  radio::RadioOptions radio;  // default noise
  const radio::BsArray bs;
  const radio::EgoArrayLayout layout;
  radio::MeasurementSynthesizer synth(radio, bs, layout);
  FMomp fmomp(FMompOptions{}, radio);
  const FMompGrid& grid = fmomp.grid();
  std::mt19937_64 rng(5);
  // Offsets up to 0.45 steps: the nearest atom is then unambiguous by at least 0.1 step.
  std::uniform_real_distribution<double> frac(-0.45, 0.45);
  std::uniform_int_distribution<int> offset(-3, 3);
  double worst[kNumDims] = {0, 0, 0, 0, 0};
  for (int trial = 0; trial < 6; ++trial) {
    const int num_paths = 1 + trial % 3;
    MultiPathCase c = fivePaths();
    std::vector<Path> paths;
    std::vector<std::array<double, kNumDims>> truth;
    std::vector<PathPrior> priors(num_paths);
    std::vector<Support> nearest;
    for (int l = 0; l < num_paths; ++l) {
      std::array<double, kNumDims> x;
      for (int k = 0; k < kNumDims; ++k) x[k] = c.supports[l][k] + frac(rng);
      const double step = grid.angleStep_rad();
      const Direction aod = radio::directionFromSpatialFrequencies(
          std::sin(x[kAodAz] * step), std::sin(x[kAodEl] * step), {0.0, 0.0});
      const Direction aoa = radio::directionFromSpatialFrequencies(
          std::sin(x[kAoaAz] * step), std::sin(x[kAoaEl] * step), {0.0, 0.0});
      paths.push_back(pathAt(x[kDelay] * grid.delayStep_s(), aod, aoa, c.gains[l], bs, layout));
      truth.push_back(x);
      nearest.push_back(c.supports[l]);
      priors[l].valid = true;
      for (int k = 0; k < kNumDims; ++k) priors[l].support[k] = c.supports[l][k] + offset(rng);
    }
    const BeamPlan plan = trackingPlanFor(grid, nearest, radio, bs.shape, layout.shape);
    const radio::Measurements meas = measure(&synth, paths, plan, 20 + trial);
    ArrayChannelEstimate est;
    fmomp.estimate(meas.arrays[kArray], meas.sqrt_tx_power, meas.noise_variance_w, priors, &est);
    EXPECT_EQ(est.num_detected, num_paths);
    for (int l = 0; l < num_paths; ++l) {
      // The estimate nearest to path l, in grid units.
      double best = 1e9;
      std::array<double, kNumDims> err{};
      for (const PathEstimate& p : est.paths) {
        std::array<double, kNumDims> e;
        double d = 0.0;
        for (int k = 0; k < kNumDims; ++k) {
          e[k] = std::abs(p.support[k] - truth[l][k]);
          d += e[k] * e[k];
        }
        if (d < best) {
          best = d;
          err = e;
        }
      }
      for (int k = 0; k < kNumDims; ++k) {
        worst[k] = std::max(worst[k], err[k]);
        EXPECT_LE(err[k], 0.5 + 1e-9) << "trial " << trial << " path " << l << " dim " << k;
      }
    }
  }
  std::printf(
      "worst off-grid errors (grid steps): delay %.3f aod az %.3f el %.3f aoa az %.3f el %.3f\n",
      worst[0], worst[1], worst[2], worst[3], worst[4]);
}

// The reported delay of an off-grid path (noise free, angles on the grid) is the parabola's
// vertex: much closer than the nearest atom, which is off by the fraction itself.
TEST(FMompTest, OffGridDelayIsInterpolated) {
  radio::RadioOptions radio;
  radio.add_noise = false;
  const radio::BsArray bs;
  const radio::EgoArrayLayout layout;
  radio::MeasurementSynthesizer synth(radio, bs, layout);
  FMompOptions on_grid_options;
  on_grid_options.subgrid_delay = false;
  FMomp fmomp(FMompOptions{}, radio);
  FMomp on_grid(on_grid_options, radio);
  const FMompGrid& grid = fmomp.grid();
  const Support j{40, 60, -60, -100, -50};
  const double step = grid.angleStep_rad();
  for (double frac : {-0.4, -0.25, -0.1, 0.1, 0.25, 0.4}) {
    const double delay_s = (j[kDelay] + frac) * grid.delayStep_s();
    const Direction aod = radio::directionFromSpatialFrequencies(std::sin(j[kAodAz] * step),
                                                                 std::sin(j[kAodEl] * step), {});
    const Direction aoa = radio::directionFromSpatialFrequencies(std::sin(j[kAoaAz] * step),
                                                                 std::sin(j[kAoaEl] * step), {});
    const std::vector<Path> paths = {pathAt(delay_s, aod, aoa, std::polar(1e-5, 0.4), bs, layout)};
    const BeamPlan plan = trackingPlanFor(grid, {j}, radio, bs.shape, layout.shape);
    const radio::Measurements meas = measure(&synth, paths, plan);
    std::vector<PathPrior> priors(1);
    priors[0].valid = true;
    priors[0].support = j;
    ArrayChannelEstimate est, est_grid;
    fmomp.estimate(meas.arrays[kArray], meas.sqrt_tx_power, meas.noise_variance_w, priors, &est);
    on_grid.estimate(meas.arrays[kArray], meas.sqrt_tx_power, meas.noise_variance_w, priors,
                     &est_grid);
    ASSERT_TRUE(est.paths[0].detected) << frac;
    EXPECT_EQ(est.paths[0].support, est_grid.paths[0].support) << frac;  // supports unchanged
    const double err = std::abs(est.paths[0].delay_rx_s - kWindowStart_s - delay_s);
    const double err_grid = std::abs(est_grid.paths[0].delay_rx_s - kWindowStart_s - delay_s);
    std::printf("offset %+.2f steps: delay error %.4f steps interpolated, %.4f on the grid\n", frac,
                err / grid.delayStep_s(), err_grid / grid.delayStep_s());
    EXPECT_LT(err, 0.1 * grid.delayStep_s()) << frac;
    EXPECT_LT(err, 0.5 * err_grid) << frac;
  }
}

TEST(FMompTest, KroneckerFactorsAndFullMatricesGiveTheSameEstimates) {
  // The separable tables are a refactoring of the same sums: tracking and acquisition on the
  // same noisy measurements must select the same atoms with the same gains.
  radio::RadioOptions radio;
  const radio::BsArray bs;
  const radio::EgoArrayLayout layout;
  radio::MeasurementSynthesizer synth(radio, bs, layout);
  FMomp separable(FMompOptions{}, radio);
  FMomp full(FMompOptions{}, radio);
  const FMompGrid& grid = separable.grid();
  const MultiPathCase c = fivePaths();
  std::vector<Path> paths;
  std::vector<PathPrior> priors(3);
  std::vector<Support> supports;
  for (int l = 0; l < 3; ++l) {
    paths.push_back(pathOnSupport(grid, c.supports[l], c.gains[l], bs, layout));
    supports.push_back(c.supports[l]);
    priors[l].valid = true;
    priors[l].support = c.supports[l];
    priors[l].support[kAodAz] += 2;
    priors[l].support[kAoaEl] -= 1;
  }
  const auto expectSame = [](const ArrayChannelEstimate& a, const ArrayChannelEstimate& b,
                             const char* what) {
    ASSERT_EQ(a.num_detected, b.num_detected) << what;
    ASSERT_EQ(a.paths.size(), b.paths.size()) << what;
    for (std::size_t i = 0; i < a.paths.size(); ++i) {
      EXPECT_EQ(a.paths[i].support, b.paths[i].support) << what << " path " << i;
      EXPECT_LT(std::abs(a.paths[i].gain - b.paths[i].gain), 1e-9 * std::abs(b.paths[i].gain))
          << what << " path " << i;
    }
  };
  const BeamPlan plan = trackingPlanFor(grid, supports, radio, bs.shape, layout.shape);
  const radio::Measurements meas = measure(&synth, paths, plan, 7);
  ArrayChannelEstimate a, b;
  separable.estimate(meas.arrays[kArray], meas.sqrt_tx_power, meas.noise_variance_w, priors, &a);
  full.estimate(withoutFactors(meas.arrays[kArray]), meas.sqrt_tx_power, meas.noise_variance_w,
                priors, &b);
  EXPECT_EQ(a.num_detected, 3);
  expectSame(a, b, "tracking");

  const BeamPlan access = BeamPlan::initialAccess(radio.num_measurements_acquisition,
                                                  radio.num_streams, bs.shape, layout.shape);
  const radio::Measurements acq = measure(&synth, paths, access, 8);
  separable.acquire(acq.arrays[kArray], acq.sqrt_tx_power, acq.noise_variance_w, &a);
  full.acquire(withoutFactors(acq.arrays[kArray]), acq.sqrt_tx_power, acq.noise_variance_w, &b);
  EXPECT_GE(a.num_detected, 1);
  expectSame(a, b, "acquisition");
}

}  // namespace
}  // namespace canyon::tracker
