// Conventional OMP (explicit Kronecker dictionary), MOMP without factoring (explicit Upsilon Psi
// columns) and F-MOMP find the same supports on the same measurements; Table I counts.
#include "tracker/fmomp/OmpReference.h"

#include <algorithm>
#include <array>
#include <chrono>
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
#include "tracker/fmomp/FMomp.h"

namespace canyon::tracker {
namespace {

using channel::Path;
using radio::Direction;

/// 4 x 4 BS and ego arrays, N_s = 2, Q = 8, N_d = 4, M = 6, angle grid 4 deg; reduced
/// dictionaries of 2 g + 1 = 5 atoms per dimension about `centre`, OMP over their 5^5 product.
struct SmallProblem : SmallRadioProblem {
  Support centre{6, 0, -3, 0, 0};
};

radio::Measurements measure(const SmallProblem& sp, const FMompGrid& grid,
                            const std::vector<Support>& truth,
                            const std::vector<std::complex<double>>& gains) {
  radio::MeasurementSynthesizer synth(sp.radio, sp.bs, sp.layout);
  synth.setClock(radio::ClockOffset(0.0, 0.0));
  channel::PathSet set;
  std::vector<radio::PathDirections> dirs;
  for (std::size_t l = 0; l < truth.size(); ++l) {
    const Direction aod = radio::globalFromBsLocal(sp.bs, grid.aodDirection(truth[l]));
    const Direction aoa = radio::globalFromEgoLocal(sp.layout, 0, 0.0, grid.aoaDirection(truth[l]));
    Path p;
    p.gain = gains[l];
    p.delay_s = 20e-9 + grid.delay_s(truth[l][kDelay]);
    p.aod_az_rad = aod.az_rad;
    p.aod_el_rad = aod.el_rad;
    p.aoa_az_rad = aoa.az_rad;
    p.aoa_el_rad = aoa.el_rad;
    set[0].push_back(p);
    dirs.push_back({grid.aodDirection(truth[l]), grid.aoaDirection(truth[l])});
  }
  std::array<radio::BeamPlan, radio::kNumEgoArrays> plans;
  plans[0] = radio::BeamPlan::tracking(dirs, sp.radio.num_measurements, sp.radio.num_streams,
                                       sp.bs.shape, sp.layout.shape);
  std::array<radio::ReceiveWindow, radio::kNumEgoArrays> windows;
  windows.fill(radio::ReceiveWindow::at(20e-9));
  radio::Measurements meas;
  EXPECT_TRUE(synth.synthesize(set, plans, windows, {0, 0.0, 0.0}, &meas, nullptr, 1));
  return meas;
}

std::vector<Support> sorted(std::vector<Support> s) {
  std::sort(s.begin(), s.end());
  return s;
}

TEST(OmpReferenceTest, OmpMompAndFMompFindTheSameSupports) {
  const SmallProblem sp;
  FMomp fmomp(sp.options, sp.radio, sp.bs.shape, sp.layout.shape);
  const FMompGrid& grid = fmomp.grid();
  Support lo = sp.centre;
  Support hi = sp.centre;
  for (int k = 0; k < kNumDims; ++k) {
    lo[k] -= 2;
    hi[k] += 2;
  }
  OmpReference omp(fmomp, lo, hi);
  MompReference momp(fmomp);
  EXPECT_EQ(omp.numAtoms(), 3125);
  std::mt19937_64 rng(3);
  double t_omp = 0.0, t_momp = 0.0, t_fmomp = 0.0;
  int trials = 0;
  for (int trial = 0; trial < 6; ++trial) {
    // Trials 0-1: one on-grid path (exact recovery is guaranteed); trials 2-5: three on-grid
    // paths in the box, delays 2 grid steps apart. With 4 x 4 arrays and a box of +-8 deg the
    // three are not resolvable and the estimates need not be the truth, but OMP (exhaustive
    // over the box), MOMP and F-MOMP must agree.
    const int num_paths = trial < 2 ? 1 : 3;
    std::vector<Support> truth;
    std::vector<std::complex<double>> gains;
    std::array<int, 3> delays{lo[kDelay], lo[kDelay] + 2, lo[kDelay] + 4};
    std::shuffle(delays.begin(), delays.end(), rng);
    for (int l = 0; l < num_paths; ++l) {
      Support j;
      j[kDelay] = delays[l];
      for (int k = 1; k < kNumDims; ++k) {
        std::uniform_int_distribution<int> pick(lo[k], hi[k]);
        j[k] = pick(rng);
      }
      truth.push_back(j);
      gains.push_back(std::polar(2e-5 / (1.0 + 0.7 * l), 1.3 * l + trial));
    }
    const radio::Measurements meas = measure(sp, grid, truth, gains);
    const radio::ArrayMeasurements& m = meas.arrays[0];

    auto start = std::chrono::steady_clock::now();
    const ReferenceEstimate r_omp = omp.estimate(m, meas.delayed_pilots, meas.sqrt_tx_power, 3);
    t_omp +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    start = std::chrono::steady_clock::now();
    const ReferenceEstimate r_momp = momp.estimate(m, meas.delayed_pilots, meas.sqrt_tx_power,
                                                   std::vector<Support>(3, sp.centre), 2, 2, 4);
    t_momp +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    ArrayChannelEstimate est;
    const std::vector<PathPrior> priors(3, PathPrior{sp.centre, true});
    start = std::chrono::steady_clock::now();
    fmomp.estimate(m, meas.sqrt_tx_power, meas.noise_variance_w, priors, &est);
    t_fmomp +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    ++trials;

    std::vector<Support> f_supports;
    for (const PathEstimate& p : est.paths) f_supports.push_back(p.support);
    if (num_paths == 3) {
      EXPECT_EQ(sorted(r_omp.supports), sorted(f_supports)) << "trial " << trial;
      EXPECT_EQ(sorted(r_momp.supports), sorted(f_supports)) << "trial " << trial;
    } else {
      // Beyond the one path the residual is round-off and the later picks are arbitrary.
      // The first selected atom of every method is the path's.
      EXPECT_EQ(r_omp.supports[0], truth[0]) << "trial " << trial;
      EXPECT_EQ(r_momp.supports[0], truth[0]) << "trial " << trial;
      EXPECT_EQ(est.paths[0].support, truth[0]) << "trial " << trial;
      EXPECT_LT(std::abs(est.paths[0].gain - gains[0]), 1e-6 * std::abs(gains[0]));
    }
    // MOMP and F-MOMP are the same algorithm: same supports in the same order, same gains.
    ASSERT_EQ(r_momp.supports.size(), 3u);
    for (int n = 0; n < num_paths; ++n) {
      const auto it = std::find_if(est.paths.begin(), est.paths.end(),
                                   [&](const PathEstimate& p) { return p.slot == n; });
      ASSERT_NE(it, est.paths.end());
      EXPECT_EQ(it->support, r_momp.supports[n]) << "trial " << trial << " slot " << n;
      EXPECT_LT(std::abs(it->gain - r_momp.gains[n]), 1e-9 * std::abs(r_momp.gains[n]));
    }
  }
  std::printf(
      "small problem (3125 atoms), per array-step: OMP %.2f ms, MOMP %.2f ms, "
      "F-MOMP %.3f ms\n",
      t_omp / trials, t_momp / trials, t_fmomp / trials);
}

TEST(OmpReferenceTest, TableIComplexity) {
  // The paper's setting: N_est = 5, N_s = 4, Q = 36, N_iter = 4, N_k^s = (32, 16, 16, 12, 12),
  // reduced dictionaries of 17 atoms per dimension.
  const ComplexitySizes sizes;
  const ComplexityCounts c = tableIComplexity(sizes);
  const double prod_s = 32.0 * 16 * 16 * 12 * 12;
  EXPECT_DOUBLE_EQ(c.omp, 5.0 * 4 * 36 * prod_s * std::pow(17.0, 5));
  EXPECT_DOUBLE_EQ(c.momp, 5.0 * 4 * 36 * 4 * 85 * prod_s);
  EXPECT_DOUBLE_EQ(c.fmomp, 5.0 * 4 * 36 * 4 * 85 * (32 + 256 + 144));
  std::printf(
      "Table I: OMP %.3g, MOMP %.3g, F-MOMP %.3g; MOMP / F-MOMP = %.0f, OMP / MOMP = "
      "%.0f\n",
      c.omp, c.momp, c.fmomp, c.momp / c.fmomp, c.omp / c.momp);
}

}  // namespace
}  // namespace canyon::tracker
