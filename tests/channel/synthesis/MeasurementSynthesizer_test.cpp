#include "channel/synthesis/MeasurementSynthesizer.h"

#include <cmath>
#include <complex>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "channel/Path.h"
#include "channel/radio/BeamPlan.h"
#include "channel/radio/Constants.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/Ura.h"
#include "channel/synthesis/ClockOffset.h"

namespace canyon::radio {
namespace {

using channel::Path;

/// Random paths around a window starting at true time `t_off_s`: delays from 5 ns before the
/// window to 10 ns after it, so that some leak in from outside.
std::vector<Path> randomPaths(int count, double t_off_s, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<Path> paths(count);
  for (Path& p : paths) {
    p.gain = std::polar(1e-5 * (0.1 + uniform(*rng)), 2.0 * kPi * uniform(*rng));
    p.delay_s = t_off_s + (-5.0 + 47.0 * uniform(*rng)) * 1e-9;
    p.aod_az_rad = wrapToPi(kPi / 2.0 + degToRad(-70.0 + 140.0 * uniform(*rng)));
    p.aod_el_rad = degToRad(-30.0 + 28.0 * uniform(*rng));
    p.aoa_az_rad = wrapToPi(2.0 * kPi * uniform(*rng));
    p.aoa_el_rad = degToRad(-30.0 + 60.0 * uniform(*rng));
    p.order = 1;
  }
  return paths;
}

BeamPlan randomPlan(int num_pairs, int num_streams, const UraShape& bs, const UraShape& ego,
                    std::mt19937_64* rng) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::vector<BeamPairDirections> pairs(num_pairs);
  for (BeamPairDirections& pair : pairs) {
    for (int n = 0; n < num_streams; ++n) {
      pair.dod_bs_local.push_back({1.2 * uniform(*rng), 0.5 * uniform(*rng)});
      pair.doa_array_local.push_back({1.5 * uniform(*rng), 0.5 * uniform(*rng)});
    }
  }
  return BeamPlan(pairs, bs, ego);
}

double relativeError(const Eigen::MatrixXcd& a, const Eigen::MatrixXcd& b) {
  return (a - b).norm() / b.norm();
}

struct SmallOrFull {
  UraShape bs;
  UraShape ego;
  int num_pairs;
};

class PathVersusTapDomainTest : public ::testing::TestWithParam<SmallOrFull> {};

TEST_P(PathVersusTapDomainTest, PathDomainEqualsExplicitTaps) {
  const SmallOrFull shapes = GetParam();
  RadioOptions options;
  options.add_noise = false;
  BsArray bs;
  bs.shape = shapes.bs;
  EgoArrayLayout layout;
  layout.shape = shapes.ego;
  MeasurementSynthesizer synth(options, bs, layout);
  synth.setClock(ClockOffset(7.3e-9, 0.04));
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 3; ++trial) {
    const int array = trial % kNumEgoArrays;
    const SynthesisStep step{17 + trial, 0.17 + 0.01 * trial, degToRad(1.5 * trial - 1.0)};
    const double start_rx_s = 63e-9;
    const double t_off_s = start_rx_s - synth.clock().errorAt(step.time_s);
    const std::vector<Path> paths = randomPaths(12, t_off_s, &rng);
    const BeamPlan plan = randomPlan(shapes.num_pairs, 4, bs.shape, layout.shape, &rng);
    ArrayMeasurements path_domain, tap_domain;
    ArrayDiagnostics diag;
    ASSERT_TRUE(synth.synthesizeArray(array, paths, plan, ReceiveWindow::at(start_rx_s), step,
                                      &path_domain, &diag));
    ASSERT_TRUE(synth.synthesizeTapDomain(array, paths, plan, ReceiveWindow::at(start_rx_s), step,
                                          &tap_domain));
    ASSERT_EQ(path_domain.y_whitened.rows(), 4);
    ASSERT_EQ(path_domain.y_whitened.cols(), shapes.num_pairs * 36);
    EXPECT_GT(tap_domain.y_whitened.norm(), 0.0);
    const double error = relativeError(path_domain.y_whitened, tap_domain.y_whitened);
    EXPECT_LT(error, 1e-9);
    std::printf("BS %dx%d, ego %dx%d, M %d: relative difference %.2g\n", shapes.bs.columns,
                shapes.bs.rows, shapes.ego.columns, shapes.ego.rows, shapes.num_pairs, error);
    EXPECT_LT(relativeError(path_domain.combiners_whitened, tap_domain.combiners_whitened), 1e-12);
    EXPECT_EQ(path_domain.precoders, plan.precoders());
    EXPECT_EQ(path_domain.window_start_rx_s, start_rx_s);
    EXPECT_GT(diag.paths_outside_window, 0);  // some paths leak in from outside the window
    // Each pair separately, too.
    for (int m = 0; m < shapes.num_pairs; ++m) {
      EXPECT_LT(relativeError(path_domain.y(m), tap_domain.y(m)), 1e-9) << "pair " << m;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, PathVersusTapDomainTest,
                         ::testing::Values(SmallOrFull{{4, 4}, {2, 2}, 6},
                                           SmallOrFull{{4, 4}, {4, 4}, 6},
                                           SmallOrFull{{16, 16}, {12, 12}, 3}));

TEST(MeasurementSynthesizerTest, WhitenedCombinersAreOrthonormal) {
  const RadioOptions options;
  MeasurementSynthesizer synth(options);
  std::mt19937_64 rng(3);
  const BeamPlan plan = randomPlan(10, 4, BsArray{}.shape, EgoArrayLayout{}.shape, &rng);
  ArrayMeasurements out;
  ASSERT_TRUE(synth.synthesizeArray(0, {}, plan, ReceiveWindow::at(0.0), {}, &out));
  for (int m = 0; m < 10; ++m) {
    // breve W_m^H breve W_m = L^{-1} W^H W L^{-H} = I, and breve W_m L_m^H = W_m.
    const Eigen::MatrixXcd gram = out.combinerWhitened(m).adjoint() * out.combinerWhitened(m);
    EXPECT_NEAR((gram - Eigen::MatrixXcd::Identity(4, 4)).norm(), 0.0, 1e-10);
    // breve W_m^H = L_m^{-1} W_m^H with L_m^{-1} lower triangular.
    const Eigen::MatrixXcd l_inv = out.whiteningInverse(m);
    EXPECT_NEAR((out.combinerWhitened(m).adjoint() - l_inv * plan.combiner(m).adjoint()).norm(),
                0.0, 1e-10);
    EXPECT_EQ(l_inv.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().norm(), 0.0);
  }
}

/// Sample covariance (over columns) of the whitened noise divided by sigma^2, and the
/// pseudo-covariance E[y y^T] / sigma^2 (zero for circular noise).
void expectWhiteNoise(const std::vector<Eigen::MatrixXcd>& samples, double sigma2) {
  Eigen::MatrixXcd cov = Eigen::MatrixXcd::Zero(4, 4);
  Eigen::MatrixXcd pseudo = Eigen::MatrixXcd::Zero(4, 4);
  Eigen::VectorXcd mean = Eigen::VectorXcd::Zero(4);
  double count = 0.0;
  for (const Eigen::MatrixXcd& y : samples) {
    cov += y * y.adjoint();
    pseudo += y * y.transpose();
    mean += y.rowwise().sum();
    count += static_cast<double>(y.cols());
  }
  cov /= count * sigma2;
  pseudo /= count * sigma2;
  mean /= count * std::sqrt(sigma2);
  const double tolerance = 5.0 / std::sqrt(count);
  EXPECT_NEAR((cov - Eigen::MatrixXcd::Identity(4, 4)).cwiseAbs().maxCoeff(), 0.0, tolerance)
      << cov;
  EXPECT_NEAR(pseudo.cwiseAbs().maxCoeff(), 0.0, tolerance);
  EXPECT_NEAR(mean.cwiseAbs().maxCoeff(), 0.0, tolerance);
}

TEST(MeasurementSynthesizerTest, WhitenedNoiseHasCovarianceSigma2Identity) {
  const RadioOptions options;
  MeasurementSynthesizer synth(options);
  std::mt19937_64 rng(5);
  std::vector<Eigen::MatrixXcd> samples;
  for (int step = 0; step < 10; ++step) {
    // Correlated beams (a tracking plan) make W^H W far from I: whitening must undo it.
    const BeamPlan plan = BeamPlan::tracking({{{0.1 * step, -0.2}, {0.3, 0.05}}}, 40, 4,
                                             BsArray{}.shape, EgoArrayLayout{}.shape);
    ArrayMeasurements out;
    ASSERT_TRUE(
        synth.synthesizeArray(1, {}, plan, ReceiveWindow::at(0.0), {step, 0.01 * step, 0.0}, &out));
    samples.push_back(out.y_whitened);
  }
  expectWhiteNoise(samples, options.noiseVarianceW());
}

TEST(MeasurementSynthesizerTest, PerAntennaNoiseWhitenedByTheCombinerIsWhite) {
  // The tap-domain reference draws n_m[q] ~ CN(0, sigma^2 I_{N_r}) per antenna and applies
  // L_m^{-1} W_m^H: the result must be CN(0, sigma^2 I_{N_s}), as the path domain draws it.
  const RadioOptions options;
  BsArray bs;
  bs.shape = {4, 4};
  EgoArrayLayout layout;
  layout.shape = {6, 6};
  MeasurementSynthesizer synth(options, bs, layout);
  std::vector<Eigen::MatrixXcd> samples;
  for (int step = 0; step < 6; ++step) {
    const BeamPlan plan =
        BeamPlan::tracking({{{0.0, -0.1}, {0.1 * step, 0.1}}}, 40, 4, bs.shape, layout.shape);
    ArrayMeasurements out;
    ASSERT_TRUE(
        synth.synthesizeTapDomain(2, {}, plan, ReceiveWindow::at(0.0), {step, 0.0, 0.0}, &out));
    samples.push_back(out.y_whitened);
  }
  expectWhiteNoise(samples, options.noiseVarianceW());
}

TEST(MeasurementSynthesizerTest, ReproducibleAndIndependentOfThreads) {
  const RadioOptions options;
  MeasurementSynthesizer synth(options);
  std::mt19937_64 rng(9);
  channel::PathSet paths;
  std::array<BeamPlan, kNumEgoArrays> plans;
  std::array<ReceiveWindow, kNumEgoArrays> windows;
  for (int a = 0; a < kNumEgoArrays; ++a) {
    paths[a] = randomPaths(12, 60e-9, &rng);
    plans[a] = randomPlan(40, 4, BsArray{}.shape, EgoArrayLayout{}.shape, &rng);
  }
  const SynthesisStep step{5, 0.05, 0.01};
  Measurements parallel, serial, again, next_step;
  ASSERT_TRUE(synth.synthesize(paths, plans, windows, step, &parallel, nullptr, 4));
  ASSERT_TRUE(synth.synthesize(paths, plans, windows, step, &serial, nullptr, 1));
  ASSERT_TRUE(synth.synthesize(paths, plans, windows, step, &again, nullptr, 2));
  ASSERT_TRUE(synth.synthesize(paths, plans, windows, {6, 0.06, 0.01}, &next_step, nullptr));
  for (int a = 0; a < kNumEgoArrays; ++a) {
    EXPECT_EQ(parallel.arrays[a].y_whitened, serial.arrays[a].y_whitened);
    EXPECT_EQ(parallel.arrays[a].y_whitened, again.arrays[a].y_whitened);
    EXPECT_NE(parallel.arrays[a].y_whitened, next_step.arrays[a].y_whitened);
    if (a > 0) {
      EXPECT_NE(parallel.arrays[a].y_whitened, parallel.arrays[0].y_whitened);
    }
  }
  EXPECT_EQ(parallel.pilots.rows(), 4);
  EXPECT_EQ(parallel.delayed_pilots.rows(), 128);
  EXPECT_NEAR(parallel.sqrt_tx_power, std::sqrt(std::pow(10.0, 1.5)), 1e-12);
  EXPECT_EQ(parallel.noise_variance_w, options.noiseVarianceW());
  // Another seed, other noise.
  RadioOptions other = options;
  other.seed = 2;
  MeasurementSynthesizer synth2(other);
  Measurements other_seed;
  ASSERT_TRUE(synth2.synthesize(paths, plans, windows, step, &other_seed, nullptr));
  EXPECT_NE(other_seed.arrays[0].y_whitened, parallel.arrays[0].y_whitened);
}

// The evaluation mode: the window a guard before the true first arrival.
TEST(MeasurementSynthesizerTest, TrueForEvaluationAcquisitionPutsTheFirstArrivalAfterTheGuard) {
  RadioOptions options;
  options.add_noise = false;
  options.acquisition_timing = AcquisitionTiming::kTrueForEvaluation;
  MeasurementSynthesizer synth(options);
  synth.setClock(ClockOffset(12.34e-9, 0.05));
  std::mt19937_64 rng(11);
  std::vector<Path> paths = randomPaths(8, 80e-9, &rng);
  const BeamPlan plan = randomPlan(4, 4, BsArray{}.shape, EgoArrayLayout{}.shape, &rng);
  double first = 1.0;
  for (const Path& p : paths) first = std::min(first, p.delay_s);
  const SynthesisStep step{100, 1.0, 0.0};
  ArrayMeasurements out;
  ArrayDiagnostics diag;
  ASSERT_TRUE(
      synth.synthesizeArray(3, paths, plan, ReceiveWindow::acquisition(), step, &out, &diag));
  EXPECT_TRUE(out.window_acquired);
  const double error = synth.clock().errorAt(1.0);
  EXPECT_NEAR(error, 12.34e-9 + 0.05e-6 * 1.0, 1e-18);
  EXPECT_NEAR(std::remainder(out.window_start_rx_s, 1e-9), 0.0, 1e-15);  // on a sample
  EXPECT_NEAR(diag.first_arrival_s, first, 0.0);
  EXPECT_NEAR(diag.window_offset_s, out.window_start_rx_s - error, 1e-18);
  EXPECT_GE(diag.first_arrival_in_window_s, options.timing_guard_s - 1e-15);
  EXPECT_LT(diag.first_arrival_in_window_s, options.timing_guard_s + 1e-9);
  // The tracker's pseudo time of arrival: delay in the window + window start = t + error.
  EXPECT_NEAR(diag.first_arrival_in_window_s + out.window_start_rx_s, first + error, 1e-18);
  // Following a path moves the window with it.
  const ReceiveWindow next = ReceiveWindow::following(out.window_start_rx_s, 10.6e-9, 2e-9, 1e-9);
  EXPECT_FALSE(next.acquire);
  EXPECT_NEAR(next.start_rx_s, out.window_start_rx_s + 8e-9, 1e-18);
}

// Acquisition from the signal, noise-free: one path at a known delay; the search's energy is the
// beamformed path energy times the pulse squared, so the detector fires on the pulse's leading
// edge at most a few samples before the path (never after it: the peak is far above the
// threshold), and the window starts the guard before the detected lag.
TEST(MeasurementSynthesizerTest, DetectedAcquisitionPlacesTheWindowFromTheSearch) {
  RadioOptions options;
  options.add_noise = false;
  MeasurementSynthesizer synth(options);
  synth.setClock(ClockOffset(3.3e-9, 0.0));
  std::mt19937_64 rng(5);
  std::vector<Path> paths = randomPaths(1, 150e-9, &rng);
  paths[0].delay_s = 150.4e-9;
  const BeamPlan plan = BeamPlan::initialAccess(160, 4, BsArray{}.shape, EgoArrayLayout{}.shape);
  const SynthesisStep step{7, 0.0, 0.0};
  ArrayMeasurements out;
  ArrayDiagnostics diag;
  ASSERT_TRUE(
      synth.synthesizeArray(1, paths, plan, ReceiveWindow::acquisition(), step, &out, &diag));
  ASSERT_FALSE(out.acquisition_missed);
  EXPECT_EQ(out.num_measurements, 160);
  EXPECT_TRUE(diag.acquisition_searched);
  EXPECT_TRUE(diag.acquisition_detected);
  const double arrival_rx_s = 150.4e-9 + 3.3e-9;              // on the receiver's clock
  const double detected_rx_s = out.window_start_rx_s + 2e-9;  // start = floor(lag - guard)
  EXPECT_NEAR(std::remainder(out.window_start_rx_s, 1e-9), 0.0, 1e-15);
  EXPECT_LE(detected_rx_s, arrival_rx_s + 1e-9);
  EXPECT_GE(detected_rx_s, arrival_rx_s - 6e-9);
  EXPECT_NEAR(diag.acquisition_timing_error_s, detected_rx_s - arrival_rx_s, 1e-15);
  EXPECT_FALSE(diag.acquisition_late_lock);
  // A path too weak for the threshold is a miss: nothing measured, the search's start kept.
  paths[0].gain *= 1e-8;
  ASSERT_TRUE(
      synth.synthesizeArray(1, paths, plan, ReceiveWindow::acquisition(), step, &out, &diag));
  EXPECT_TRUE(out.acquisition_missed);
  EXPECT_EQ(out.num_measurements, 0);
  EXPECT_TRUE(diag.acquisition_searched);
  EXPECT_FALSE(diag.acquisition_detected);
  // Late lock: the weakest detectable amplitude of one path (bisection, noise-free so exact to
  // the bisection), then a path 3x (9.5 dB) above it at 170 ns behind a first path 12 dB below
  // that (2.5 dB under the detectable level, within 20 dB of the strongest: significant).
  Path one = paths[0];
  one.delay_s = 170.0e-9;
  const std::complex<double> unit = one.gain / std::abs(one.gain);
  double lo = 1e-12, hi = 1e-4;  // amplitudes: missed, detected
  for (int i = 0; i < 60; ++i) {
    const double mid = std::sqrt(lo * hi);
    one.gain = mid * unit;
    ASSERT_TRUE(
        synth.synthesizeArray(1, {one}, plan, ReceiveWindow::acquisition(), step, &out, &diag));
    (diag.acquisition_detected ? hi : lo) = mid;
  }
  std::vector<Path> two = {paths[0], one};
  two[1].gain = 3.0 * hi * unit;
  two[0].gain = two[1].gain * std::pow(10.0, -12.0 / 20.0);
  ASSERT_TRUE(synth.synthesizeArray(1, two, plan, ReceiveWindow::acquisition(), step, &out, &diag));
  ASSERT_TRUE(diag.acquisition_detected);
  EXPECT_TRUE(diag.acquisition_late_lock);
  EXPECT_GT(out.window_start_rx_s, 150.4e-9 + 3.3e-9);  // the first path lies before the window
  EXPECT_NEAR(diag.acquisition_timing_error_s, 170e-9 - 150.4e-9, 4e-9);
}

// A drifted clock: 10 s at -0.05 ppm put the receiver's clock 500 ns behind, so a path of 150 ns
// arrives at -350 ns on it, before a search that starts at the frame's start (0): a miss. A
// re-acquisition that searches from the receiver's own earlier timing finds it, and places the
// window as from any search (the guard before the detected lag).
TEST(MeasurementSynthesizerTest, AReacquisitionSearchesWhereTheReceiverAsks) {
  RadioOptions options;
  options.add_noise = false;
  MeasurementSynthesizer synth(options);
  synth.setClock(ClockOffset(0.0, -0.05));
  std::mt19937_64 rng(5);
  std::vector<Path> paths = randomPaths(1, 150e-9, &rng);
  paths[0].delay_s = 150.4e-9;
  const BeamPlan plan = BeamPlan::initialAccess(160, 4, BsArray{}.shape, EgoArrayLayout{}.shape);
  const SynthesisStep step{7, 10.0, 0.0};
  const double arrival_rx_s = 150.4e-9 + synth.clock().errorAt(10.0);
  ASSERT_NEAR(arrival_rx_s, 150.4e-9 - 500e-9, 1e-12);
  ArrayMeasurements out;
  ArrayDiagnostics diag;
  ASSERT_TRUE(
      synth.synthesizeArray(1, paths, plan, ReceiveWindow::acquisition(), step, &out, &diag));
  EXPECT_TRUE(out.acquisition_missed);
  EXPECT_DOUBLE_EQ(out.window_start_rx_s, options.acquisition_search_start_s);
  const double search_start_rx_s = -600e-9;
  ASSERT_TRUE(synth.synthesizeArray(
      1, paths, plan, ReceiveWindow::acquisitionFrom(search_start_rx_s), step, &out, &diag));
  ASSERT_FALSE(out.acquisition_missed);
  EXPECT_TRUE(diag.acquisition_detected);
  const double detected_rx_s = out.window_start_rx_s + options.timing_guard_s;
  EXPECT_LE(detected_rx_s, arrival_rx_s + 1e-9);
  EXPECT_GE(detected_rx_s, arrival_rx_s - 6e-9);
  EXPECT_TRUE(std::isnan(ReceiveWindow::acquisition().search_start_rx_s));
}

TEST(MeasurementSynthesizerTest, ClockOffsetIsSeededAndSlow) {
  RadioOptions options;
  const ClockOffset a(options);
  const ClockOffset b(options);
  EXPECT_EQ(a.initialError_s(), b.initialError_s());
  EXPECT_EQ(a.drift_ppm(), b.drift_ppm());
  EXPECT_LE(std::abs(a.drift_ppm()), options.clock_drift_ppm);
  options.seed = 99;
  const ClockOffset c(options);
  EXPECT_NE(a.initialError_s(), c.initialError_s());
  // Over one 10 ms step the error moves by at most drift * 10 ms (0.5 ps at 0.05 ppm).
  EXPECT_LE(std::abs(a.errorAt(0.01) - a.errorAt(0.0)), 0.05e-6 * 0.01 + 1e-20);
}

/// Link budget by hand: SNR = P_t[dBm] - FSPL[dB] - kTB[dBm], FSPL = 20 log10(4 pi d / lambda).
double handLinkBudgetSnrDb(double distance_m) {
  const double lambda = 299792458.0 / 73e9;
  const double fspl_db = 20.0 * std::log10(4.0 * kPi * distance_m / lambda);
  const double ktb_dbm = 10.0 * std::log10(1.380649e-23 * 290.0 * 1e9) + 30.0;
  return 45.0 - fspl_db - ktb_dbm;
}

TEST(MeasurementSynthesizerTest, LosSnrMatchesTheLinkBudget) {
  const RadioOptions options;
  MeasurementSynthesizer synth(options);
  const BsArray bs;
  const EgoArrayLayout layout;
  for (double distance : {20.0, 100.0}) {
    // Right array (index 2) of a vehicle heading +x, BS straight across.
    const Eigen::Vector3d array_pos = bs.position_world_m + Eigen::Vector3d(0.0, distance, 0.0);
    Path los;
    los.gain = options.wavelength_m() / (4.0 * kPi * distance);  // isotropic free space
    los.delay_s = distance / kSpeedOfLight_mps;
    los.aod_az_rad = kPi / 2.0;
    los.aoa_az_rad = -kPi / 2.0;
    (void)array_pos;
    const Direction dod = bsLocalFromGlobal(bs, {los.aod_az_rad, los.aod_el_rad});
    const Direction doa = egoLocalFromGlobal(layout, 2, 0.0, {los.aoa_az_rad, los.aoa_el_rad});
    EXPECT_NEAR(dod.az_rad, 0.0, 1e-15);
    EXPECT_NEAR(doa.az_rad, 0.0, 1e-15);
    const BeamPlan plan = BeamPlan::tracking({{dod, doa}}, 40, 4, bs.shape, layout.shape);
    ArrayMeasurements out;
    ArrayDiagnostics diag;
    ASSERT_TRUE(synth.synthesizeArray(2, {los}, plan, ReceiveWindow::acquisition(), {0, 0.0, 0.0},
                                      &out, &diag));
    const double expected = handLinkBudgetSnrDb(distance);
    EXPECT_NEAR(diag.strongest_path_snr_db, expected, 1e-9) << distance;
    EXPECT_NEAR(diag.strongest_path_beamformed_snr_db, expected + 10.0 * std::log10(256.0 * 144.0),
                1e-9);
    // Beams on the path capture most, never more, of the ideal array gain (per stream P_t/N_s).
    EXPECT_LT(diag.measured_snr_db, diag.strongest_path_beamformed_snr_db);
    EXPECT_GT(diag.measured_snr_db, diag.strongest_path_beamformed_snr_db - 25.0);
    std::printf("LOS at %.0f m: per-antenna SNR %.2f dB, beamformed %.2f dB, measured %.2f dB\n",
                distance, diag.strongest_path_snr_db, diag.strongest_path_beamformed_snr_db,
                diag.measured_snr_db);
  }
  EXPECT_NEAR(handLinkBudgetSnrDb(20.0), 33.24, 0.01);
  EXPECT_NEAR(handLinkBudgetSnrDb(100.0), 19.26, 0.01);
}

TEST(MeasurementSynthesizerTest, MismatchedPlanIsRefusedAndEmptyPlanGivesNoMeasurement) {
  const RadioOptions options;
  MeasurementSynthesizer synth(options);
  std::mt19937_64 rng(1);
  const BeamPlan wrong = randomPlan(2, 3, BsArray{}.shape, EgoArrayLayout{}.shape, &rng);
  ArrayMeasurements out;
  EXPECT_FALSE(synth.synthesizeArray(0, {}, wrong, {}, {}, &out));
  const BeamPlan wrong_shape = randomPlan(2, 4, {8, 8}, EgoArrayLayout{}.shape, &rng);
  EXPECT_FALSE(synth.synthesizeArray(0, {}, wrong_shape, {}, {}, &out));
  EXPECT_TRUE(synth.synthesizeArray(0, {}, BeamPlan(), {}, {}, &out));
  EXPECT_EQ(out.num_measurements, 0);
  EXPECT_EQ(out.y_whitened.cols(), 0);
}

TEST(MeasurementSynthesizerTest, CoincidentBeamsAreRegularisedNotFatal) {
  RadioOptions options;
  MeasurementSynthesizer synth(options);
  const Direction d{0.1, -0.1};
  const BeamPlan plan({{{d, d, d, d}, {d, d, d, d}}}, BsArray{}.shape, EgoArrayLayout{}.shape);
  ArrayMeasurements out;
  ArrayDiagnostics diag;
  ASSERT_TRUE(synth.synthesizeArray(0, {}, plan, ReceiveWindow::at(0.0), {}, &out, &diag));
  EXPECT_EQ(diag.regularised_combiners, 1);
  EXPECT_TRUE(out.y_whitened.allFinite());
}

}  // namespace
}  // namespace canyon::radio
