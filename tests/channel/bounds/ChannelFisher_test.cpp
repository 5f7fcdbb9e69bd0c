#include "channel/bounds/ChannelFisher.h"

#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "channel/bounds/FisherAlgebra.h"
#include "channel/radio/BeamPlan.h"
#include "channel/radio/Constants.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/RaisedCosinePulse.h"
#include "channel/radio/Ura.h"
#include "channel/synthesis/MeasurementSynthesizer.h"

namespace canyon::bounds {
namespace {

using channel::Path;
using radio::Direction;

/// A noise-free, clock-error-free radio (the tests place paths in the window exactly).
radio::RadioOptions quietRadio() {
  radio::RadioOptions o;
  o.add_noise = false;
  o.clock_offset_initial_sd_s = 0.0;
  o.clock_drift_ppm = 0.0;
  return o;
}

/// Three paths of array 0 (front) at heading 0.05 rad, delays inside a window at 100 ns.
std::vector<Path> threePaths() {
  std::vector<Path> paths(3);
  paths[0].gain = std::polar(2e-6, 0.3);
  paths[0].delay_s = 103.3e-9;
  paths[0].aoa_az_rad = 0.35;
  paths[0].aoa_el_rad = 0.08;
  paths[0].aod_az_rad = radio::wrapToPi(kPi / 2 + 0.4);
  paths[0].aod_el_rad = -0.12;
  paths[1].gain = std::polar(1.2e-6, -2.0);
  paths[1].delay_s = 108.45e-9;
  paths[1].aoa_az_rad = -0.5;
  paths[1].aoa_el_rad = -0.05;
  paths[1].aod_az_rad = radio::wrapToPi(kPi / 2 - 0.2);
  paths[1].aod_el_rad = -0.2;
  paths[1].order = 1;
  paths[2].gain = std::polar(0.7e-6, 1.0);
  paths[2].delay_s = 104.1e-9;
  paths[2].aoa_az_rad = 0.3;
  paths[2].aoa_el_rad = -0.1;
  paths[2].aod_az_rad = radio::wrapToPi(kPi / 2 + 0.45);
  paths[2].aod_el_rad = -0.1;
  paths[2].order = 1;
  return paths;
}

constexpr double kHeading = 0.05;
constexpr double kWindowStart = 100e-9;

/// Tracking beams at the paths' own local directions (as the tracker would point them).
radio::BeamPlan plan(const std::vector<Path>& paths, const radio::BsArray& bs,
                     const radio::EgoArrayLayout& layout, int num_pairs) {
  std::vector<radio::PathDirections> estimates;
  for (const Path& p : paths)
    estimates.push_back(
        {radio::bsLocalFromGlobal(bs, {p.aod_az_rad, p.aod_el_rad}),
         radio::egoLocalFromGlobal(layout, 0, kHeading, {p.aoa_az_rad, p.aoa_el_rad})});
  return radio::BeamPlan::tracking(estimates, num_pairs, 4, bs.shape, layout.shape);
}

radio::Measurements synthesize(radio::MeasurementSynthesizer& synth, const std::vector<Path>& paths,
                               const radio::BeamPlan& beams) {
  channel::PathSet set;
  set[0] = paths;
  std::array<radio::BeamPlan, radio::kNumEgoArrays> plans;
  plans[0] = beams;
  std::array<radio::ReceiveWindow, radio::kNumEgoArrays> windows;
  windows.fill(radio::ReceiveWindow::at(kWindowStart));
  radio::Measurements out;
  EXPECT_TRUE(synth.synthesize(set, plans, windows, {0, 0.0, kHeading}, &out));
  return out;
}

TEST(ChannelFisher, MeanIsTheSynthesizersNoiseFreeMeasurement) {
  const radio::RadioOptions radio = quietRadio();
  radio::MeasurementSynthesizer synth(radio);
  const std::vector<Path> paths = threePaths();
  const radio::Measurements m =
      synthesize(synth, paths, plan(paths, synth.bs(), synth.layout(), 8));
  const ChannelFisher fisher(radio);
  const Eigen::MatrixXcd mu = fisher.mean(
      ChannelFisher::localPaths(paths, 0, kHeading, kWindowStart, synth.bs(), synth.layout()),
      m.arrays[0], m);
  EXPECT_LT((mu - m.arrays[0].y_whitened).norm(), 1e-10 * m.arrays[0].y_whitened.norm());
}

// J = (2 / sigma^2) Re{D^H D} with D from central differences of the synthesizer (noise-free).
TEST(ChannelFisher, InformationMatchesNumericalDerivativesOfTheSynthesizer) {
  const radio::RadioOptions radio = quietRadio();
  radio::MeasurementSynthesizer synth(radio);
  const std::vector<Path> paths = threePaths();
  const radio::BeamPlan beams = plan(paths, synth.bs(), synth.layout(), 8);
  const radio::Measurements m0 = synthesize(synth, paths, beams);
  const ChannelFisher fisher(radio);
  const Eigen::MatrixXd j = fisher.fullInformation(
      ChannelFisher::localPaths(paths, 0, kHeading, kWindowStart, synth.bs(), synth.layout()),
      m0.arrays[0], m0);
  const int n = 7 * static_cast<int>(paths.size());
  ASSERT_EQ(j.rows(), n);
  Eigen::MatrixXcd d(m0.arrays[0].y_whitened.size(), n);
  for (int k = 0; k < n; ++k) {
    const int l = k / 7, t = k % 7;
    const auto perturbed = [&](double sign) {
      std::vector<Path> p = paths;
      Path& q = p[static_cast<std::size_t>(l)];
      const double step[7] = {
          1e-13, 1e-6, 1e-6, 1e-6, 1e-6, 1e-3 * std::abs(q.gain), 1e-3 * std::abs(q.gain)};
      const double h = sign * step[t];
      switch (t) {
        case 0:
          q.delay_s += h;
          break;
        case 1:
          q.aoa_az_rad += h;
          break;  // local az = global az - heading - yaw
        case 2:
          q.aoa_el_rad += h;
          break;
        case 3:
          q.aod_az_rad += h;
          break;
        case 4:
          q.aod_el_rad += h;
          break;
        case 5:
          q.gain += h;
          break;
        default:
          q.gain += std::complex<double>(0.0, h);
          break;
      }
      const radio::Measurements m = synthesize(synth, p, beams);
      return std::pair<Eigen::MatrixXcd, double>(m.arrays[0].y_whitened, step[t]);
    };
    const auto [plus, h] = perturbed(1.0);
    const auto [minus, h2] = perturbed(-1.0);
    const Eigen::MatrixXcd diff = (plus - minus) / (2.0 * h);
    d.col(k) = Eigen::Map<const Eigen::VectorXcd>(diff.data(), diff.size());
  }
  const Eigen::MatrixXd numerical = (2.0 / m0.noise_variance_w) * (d.adjoint() * d).real();
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      EXPECT_NEAR(j(a, b), numerical(a, b), 1e-5 * std::sqrt(numerical(a, a) * numerical(b, b)))
          << "entry (" << a << ", " << b << ")";
}

// One path, one stream, an impulse pilot and a sinc pulse (roll-off 0): the taps are the
// pulse's samples and the sampled model is the classical one. For the sinc,
// sum_d sinc'(d - x)^2 = (2 pi)^2 int_{-1/2}^{1/2} nu^2 d nu = pi^2 / 3 and sum_d sinc sinc' = 0,
// so var(tau) = 1 / (8 pi^2 B_rms^2 SNR), B_rms^2 = 1 / (12 T_s^2), SNR = |sqrt(P_t) alpha|^2 /
// sigma^2, the gain unknown.
TEST(ChannelFisher, DelayBoundOfOnePathIsTheClassicalFormula) {
  radio::RadioOptions radio = quietRadio();
  radio.rolloff = 0.0;
  radio.num_taps = 1001;
  const ChannelFisher fisher(radio);
  radio::ArrayMeasurements m;
  m.num_measurements = 1;
  m.num_streams = 1;
  m.num_pilots = radio.num_taps;
  m.combiners_horizontal = Eigen::MatrixXcd::Ones(1, 1);
  m.combiners_vertical = Eigen::MatrixXcd::Ones(1, 1);
  m.precoders_horizontal = Eigen::MatrixXcd::Ones(1, 1);
  m.precoders_vertical = Eigen::MatrixXcd::Ones(1, 1);
  m.whitening = Eigen::MatrixXcd::Ones(1, 1);
  radio::Measurements all;
  all.delayed_pilots = Eigen::MatrixXcd::Identity(radio.num_taps, radio.num_taps);  // s[1] = 1
  all.sqrt_tx_power = 3.0;
  all.noise_variance_w = 2e-12;
  LocalPath p;
  p.gain = std::polar(1e-6, 0.7);
  for (double tau_samples : {500.0, 500.25, 500.5, 500.9}) {
    p.delay_in_window_s = tau_samples * radio.sample_period_s;
    const Eigen::MatrixXd j = fisher.fullInformation({p}, m, all);
    const int idx[3] = {kDelay, 5, 6};
    Eigen::Matrix3d sub;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) sub(a, b) = j(idx[a], idx[b]);
    Eigen::MatrixXd cov;
    ASSERT_TRUE(inverseInformation(sub, &cov));
    const double snr = std::norm(all.sqrt_tx_power * p.gain) / all.noise_variance_w;
    const double b_rms2 = 1.0 / (12.0 * radio.sample_period_s * radio.sample_period_s);
    const double expected = 1.0 / (8.0 * kPi * kPi * b_rms2 * snr);
    // The 1001-tap window truncates the 1/d^2 tails of sinc'^2: about 0.1 %.
    EXPECT_NEAR(cov(0, 0) / expected, 1.0, 3e-3) << "tau = " << tau_samples << " T_s";
  }
}

// The same set-up with the default raised cosine (beta = 0.4, 64 taps): the sampled model's
// exact bound var(tau) = sigma^2 / (2 |c|^2 (sum f'^2 - (sum f f')^2 / sum f^2)), f_d =
// f_p(d T_s - tau), with f' from central differences of f_p (not the code's derivative).
TEST(ChannelFisher, DelayBoundOfOnePathIsTheSampledModelsClosedForm) {
  radio::RadioOptions radio = quietRadio();
  radio.num_taps = 64;
  const ChannelFisher fisher(radio);
  const radio::RaisedCosinePulse pulse(radio.sample_period_s, radio.rolloff);
  radio::ArrayMeasurements m;
  m.num_measurements = 1;
  m.num_streams = 1;
  m.num_pilots = radio.num_taps;
  m.combiners_horizontal = m.combiners_vertical = Eigen::MatrixXcd::Ones(1, 1);
  m.precoders_horizontal = m.precoders_vertical = Eigen::MatrixXcd::Ones(1, 1);
  m.whitening = Eigen::MatrixXcd::Ones(1, 1);
  radio::Measurements all;
  all.delayed_pilots = Eigen::MatrixXcd::Identity(radio.num_taps, radio.num_taps);
  all.sqrt_tx_power = 2.0;
  all.noise_variance_w = 1e-12;
  LocalPath p;
  p.gain = std::polar(1e-6, -1.1);
  for (double tau_samples : {30.0, 30.3, 30.5, 31.85}) {
    p.delay_in_window_s = tau_samples * radio.sample_period_s;
    const Eigen::MatrixXd j = fisher.fullInformation({p}, m, all);
    const int idx[3] = {kDelay, 5, 6};
    Eigen::Matrix3d sub;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) sub(a, b) = j(idx[a], idx[b]);
    Eigen::MatrixXd cov;
    ASSERT_TRUE(inverseInformation(sub, &cov));
    double ff = 0.0, fd = 0.0, dd = 0.0;
    const double h = 1e-4 * radio.sample_period_s;
    for (int d = 0; d < radio.num_taps; ++d) {
      const double t = d * radio.sample_period_s - p.delay_in_window_s;
      const double f = pulse.value(t);
      const double df = (pulse.value(t + h) - pulse.value(t - h)) / (2.0 * h);
      ff += f * f;
      fd += f * df;
      dd += df * df;
    }
    const double c2 = std::norm(all.sqrt_tx_power * p.gain);
    const double expected = all.noise_variance_w / (2.0 * c2 * (dd - fd * fd / ff));
    EXPECT_NEAR(cov(0, 0) / expected, 1.0, 1e-6) << "tau = " << tau_samples << " T_s";
  }
}

// A horizontal ULA of N elements, two orthogonal DFT beams at v0 -+ 1/N (so the whitening is
// the identity), a one-element BS and an impulse pilot per stream. With the gain unknown
//   var(v) = sigma^2 / (2 |c|^2 ||y||^2 (||r'||^2 - |r^H r'|^2 / ||r||^2)),  ||y||^2 = 2,
//   r_i = N^{-1/2} sum_n exp(j pi n (v_i - v0)),  r_i' = N^{-1/2} sum_n (-j pi n) exp(...),
// and var(az) = var(v) / cos(az)^2 at el = 0.
TEST(ChannelFisher, AzimuthBoundOfAUlaWithTwoBeams) {
  const int n = 12;
  const double az = 0.3;
  const double v0 = std::sin(az);
  radio::RadioOptions radio = quietRadio();
  radio.num_taps = 1;
  const ChannelFisher fisher(radio);
  radio::ArrayMeasurements m;
  m.num_measurements = 1;
  m.num_streams = 2;
  m.num_pilots = 2;
  const double beam[2] = {v0 - 1.0 / n, v0 + 1.0 / n};
  m.combiners_horizontal.resize(n, 2);
  for (int i = 0; i < 2; ++i)
    m.combiners_horizontal.col(i) = radio::steeringVector1d(beam[i], n) / std::sqrt(double(n));
  m.combiners_vertical = Eigen::MatrixXcd::Ones(1, 2);
  m.precoders_horizontal = Eigen::MatrixXcd::Ones(1, 2);
  m.precoders_vertical = Eigen::MatrixXcd::Ones(1, 2);
  m.whitening = Eigen::MatrixXcd::Identity(2, 2);
  radio::Measurements all;
  all.delayed_pilots = Eigen::MatrixXcd::Identity(2, 2);  // s[1] = e_1, s[2] = e_2, one tap
  all.sqrt_tx_power = 1.0;
  all.noise_variance_w = 1e-12;
  LocalPath p;
  p.gain = std::polar(1e-6, -0.4);
  p.aoa_local = {az, 0.0};
  const Eigen::MatrixXd j = fisher.fullInformation({p}, m, all);
  const int idx[3] = {kAoaAz, 5, 6};
  Eigen::Matrix3d sub;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) sub(a, b) = j(idx[a], idx[b]);
  Eigen::MatrixXd cov;
  ASSERT_TRUE(inverseInformation(sub, &cov));
  std::complex<double> r[2], dr[2];
  for (int i = 0; i < 2; ++i) {
    r[i] = dr[i] = 0.0;
    for (int e = 0; e < n; ++e) {
      const std::complex<double> phase =
          std::polar(1.0 / std::sqrt(double(n)), kPi * e * (beam[i] - v0));
      r[i] += phase;
      dr[i] += std::complex<double>(0.0, -kPi * e) * phase;
    }
  }
  const double rr = std::norm(r[0]) + std::norm(r[1]);
  const double dd = std::norm(dr[0]) + std::norm(dr[1]);
  const std::complex<double> rd = std::conj(r[0]) * dr[0] + std::conj(r[1]) * dr[1];
  const double c2 = std::norm(all.sqrt_tx_power * p.gain);
  const double var_v = all.noise_variance_w / (2.0 * c2 * 2.0 * (dd - std::norm(rd) / rr));
  const double expected = var_v / (std::cos(az) * std::cos(az));
  EXPECT_NEAR(cov(0, 0) / expected, 1.0, 1e-9);
}

TEST(ChannelFisher, VarianceHalvesWhenTheNoisePowerHalves) {
  const radio::RadioOptions radio = quietRadio();
  radio::MeasurementSynthesizer synth(radio);
  const std::vector<Path> paths = threePaths();
  radio::Measurements m = synthesize(synth, paths, plan(paths, synth.bs(), synth.layout(), 12));
  const ChannelFisher fisher(radio);
  const std::vector<LocalPath> local =
      ChannelFisher::localPaths(paths, 0, kHeading, kWindowStart, synth.bs(), synth.layout());
  const ArrayChannelFisher a = fisher.compute(local, m.arrays[0], m);
  m.noise_variance_w *= 0.5;
  const ArrayChannelFisher b = fisher.compute(local, m.arrays[0], m);
  ASSERT_EQ(a.paths.size(), 3u);
  ASSERT_EQ(b.paths.size(), 3u);
  for (std::size_t k = 0; k < paths.size(); ++k) {
    ASSERT_TRUE(a.bounds[k].valid && b.bounds[k].valid);
    const double r = std::sqrt(0.5);
    EXPECT_NEAR(b.bounds[k].delay_s / a.bounds[k].delay_s, r, 1e-9);
    EXPECT_NEAR(b.bounds[k].aoa_az_rad / a.bounds[k].aoa_az_rad, r, 1e-9);
    EXPECT_NEAR(b.bounds[k].aoa_el_rad / a.bounds[k].aoa_el_rad, r, 1e-9);
    EXPECT_NEAR(b.bounds[k].aod_az_rad / a.bounds[k].aod_az_rad, r, 1e-9);
    EXPECT_NEAR(b.bounds[k].aod_el_rad / a.bounds[k].aod_el_rad, r, 1e-9);
  }
}

// The bound is attained: the maximum-likelihood delay of one path (gain unknown, angles known)
// from the synthesizer's noisy measurements, over 300 noise draws at an energy SNR of 40 dB, has
// the variance the bound gives (a missing factor 2 in J or a wrong sigma^2 convention would be
// a ratio of 2 or 1/2; the sampling error of the variance over 300 draws is about 8 %).
TEST(ChannelFisher, MaximumLikelihoodDelayAttainsTheBound) {
  radio::RadioOptions radio = quietRadio();
  radio.add_noise = true;
  radio.seed = 20261218;
  radio::MeasurementSynthesizer synth(radio);
  std::vector<Path> paths = {threePaths()[0]};
  const radio::BeamPlan beams = plan(paths, synth.bs(), synth.layout(), 4);
  const ChannelFisher fisher(radio);
  // Scale the gain to an energy SNR of 1e4 over the step's samples.
  radio::Measurements m = synthesize(synth, paths, beams);
  std::vector<LocalPath> local =
      ChannelFisher::localPaths(paths, 0, kHeading, kWindowStart, synth.bs(), synth.layout());
  const double energy = fisher.compute(local, m.arrays[0], m).energy_snr[0];
  paths[0].gain *= std::sqrt(1e4 / energy);
  local[0].gain = paths[0].gain;
  const Eigen::MatrixXd j = fisher.fullInformation(local, m.arrays[0], m);
  const int idx[3] = {kDelay, 5, 6};
  Eigen::Matrix3d sub;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) sub(a, b) = j(idx[a], idx[b]);
  Eigen::MatrixXd cov;
  ASSERT_TRUE(inverseInformation(sub, &cov));
  const double bound_var = cov(0, 0);
  // Concentrated likelihood |m(tau)^H y|^2 / ||m(tau)||^2, m the unit-gain mean.
  LocalPath unit = local[0];
  unit.gain = 1.0;
  const auto score = [&](const Eigen::MatrixXcd& y, double tau) {
    unit.delay_in_window_s = tau;
    const Eigen::MatrixXcd mu = fisher.mean({unit}, m.arrays[0], m);
    return std::norm((mu.conjugate().cwiseProduct(y)).sum()) / mu.squaredNorm();
  };
  const double tau0 = local[0].delay_in_window_s;
  const int trials = 300;
  double sum = 0.0, sum2 = 0.0;
  for (int k = 0; k < trials; ++k) {
    channel::PathSet set;
    set[0] = paths;
    std::array<radio::BeamPlan, radio::kNumEgoArrays> plans;
    plans[0] = beams;
    std::array<radio::ReceiveWindow, radio::kNumEgoArrays> windows;
    windows.fill(radio::ReceiveWindow::at(kWindowStart));
    radio::Measurements noisy;
    ASSERT_TRUE(synth.synthesize(set, plans, windows, {k, 0.0, kHeading}, &noisy));
    const Eigen::MatrixXcd& y = noisy.arrays[0].y_whitened;
    // Golden-section search over +-0.05 T_s (about 15 bound standard deviations).
    double lo = tau0 - 0.05e-9, hi = tau0 + 0.05e-9;
    const double g = (std::sqrt(5.0) - 1.0) / 2.0;
    double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    double f1 = score(y, x1), f2 = score(y, x2);
    for (int it = 0; it < 60; ++it) {
      if (f1 > f2) {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - g * (hi - lo);
        f1 = score(y, x1);
      } else {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + g * (hi - lo);
        f2 = score(y, x2);
      }
    }
    const double e = 0.5 * (lo + hi) - tau0;
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / trials;
  const double var = sum2 / trials - mean * mean;
  EXPECT_LT(std::abs(mean), 4.0 * std::sqrt(bound_var / trials));  // unbiased
  EXPECT_NEAR(var / bound_var, 1.0, 0.25) << "var " << var << " bound " << bound_var;
  RecordProperty("variance_over_bound", std::to_string(var / bound_var));
}

TEST(ChannelFisher, WeakPathsAreLeftOutAndUnmeasuredArraysGiveNothing) {
  const radio::RadioOptions radio = quietRadio();
  radio::MeasurementSynthesizer synth(radio);
  std::vector<Path> paths = threePaths();
  paths[2].gain *= 1e-9;  // far below the noise
  const radio::Measurements m =
      synthesize(synth, paths, plan(paths, synth.bs(), synth.layout(), 8));
  const ChannelFisher fisher(radio);
  const std::vector<LocalPath> local =
      ChannelFisher::localPaths(paths, 0, kHeading, kWindowStart, synth.bs(), synth.layout());
  const ArrayChannelFisher a = fisher.compute(local, m.arrays[0], m);
  EXPECT_EQ(a.paths, (std::vector<int>{0, 1}));
  EXPECT_FALSE(a.bounds[2].valid);
  EXPECT_LT(a.energy_snr[2], 1.0);
  const ArrayChannelFisher none = fisher.compute(local, m.arrays[1], m);  // M = 0
  EXPECT_TRUE(none.paths.empty());
  EXPECT_EQ(none.information.rows(), 0);
}

// max_paths keeps the most energetic paths; the others are treated as known, so the kept
// paths' bounds can only shrink (no nuisance coupling to them): still a lower bound.
TEST(ChannelFisher, MaxPathsKeepsTheStrongestAndStaysALowerBound) {
  const radio::RadioOptions radio = quietRadio();
  radio::MeasurementSynthesizer synth(radio);
  const std::vector<Path> paths = threePaths();
  const radio::Measurements m =
      synthesize(synth, paths, plan(paths, synth.bs(), synth.layout(), 12));
  const std::vector<LocalPath> local =
      ChannelFisher::localPaths(paths, 0, kHeading, kWindowStart, synth.bs(), synth.layout());
  ChannelFisherOptions all_paths;
  all_paths.max_paths = 0;
  const ArrayChannelFisher a = ChannelFisher(radio, all_paths).compute(local, m.arrays[0], m);
  ChannelFisherOptions one;
  one.max_paths = 1;
  const ArrayChannelFisher b = ChannelFisher(radio, one).compute(local, m.arrays[0], m);
  ASSERT_EQ(a.paths.size(), 3u);
  ASSERT_EQ(b.paths.size(), 1u);
  const int kept = b.paths[0];
  for (std::size_t k = 0; k < paths.size(); ++k)
    EXPECT_GE(b.energy_snr[kept], b.energy_snr[k]);  // the most energetic one
  ASSERT_TRUE(a.bounds[kept].valid && b.bounds[kept].valid);
  EXPECT_LE(b.bounds[kept].delay_s, a.bounds[kept].delay_s * (1.0 + 1e-12));
  EXPECT_LE(b.bounds[kept].aoa_az_rad, a.bounds[kept].aoa_az_rad * (1.0 + 1e-12));
}

TEST(ChannelFisher, RejectsBadOptions) {
  ChannelFisherOptions o;
  o.min_path_energy_snr = -1.0;
  EXPECT_THROW(ChannelFisher(quietRadio(), o), std::invalid_argument);
  o = {};
  o.max_paths = -1;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_paths"), std::string::npos) << why;
}

}  // namespace
}  // namespace canyon::bounds
