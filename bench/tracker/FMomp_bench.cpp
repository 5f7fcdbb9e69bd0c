// F-MOMP benchmarks: one tracking step of the four arrays (ChannelTracker, single thread and
// OpenMP), one array-step of F-MOMP, MOMP and OMP on the same measurements (MOMP/OMP on a
// reduced problem, full size is infeasible for them), and the initial acquisition.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <vector>

#include <Eigen/Core>

#include "channel/Path.h"
#include "channel/radio/BeamPlan.h"
#include "channel/radio/Constants.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/ReceiveWindow.h"
#include "channel/radio/Ura.h"
#include "channel/synthesis/ClockOffset.h"
#include "channel/synthesis/MeasurementSynthesizer.h"
#include "tests/tracker/fmomp/GeometricPaths.h"
#include "tests/tracker/fmomp/SmallProblem.h"
#include "tracker/fmomp/ChannelTracker.h"
#include "tracker/fmomp/FMomp.h"
#include "tracker/fmomp/OmpReference.h"

namespace canyon::tracker {
namespace {

using channel::Path;
using radio::Direction;

/// LOS, ground and two wall reflections from the BS to each array of a car at (x, -1.75),
/// heading 0; paths behind an array (|local az| > 85 deg) are dropped.
channel::PathSet carPaths(double x, const radio::BsArray& bs, const radio::EgoArrayLayout& layout,
                          double wavelength_m) {
  std::vector<test::ReflectingPlane> planes = test::groundAndWall();
  planes.push_back({Eigen::Vector3d(0, 30, 0), Eigen::Vector3d(0, -1, 0), 0.3});
  channel::PathSet set;
  for (int a = 0; a < radio::kNumEgoArrays; ++a)
    set[a] =
        test::posePaths(bs, layout, a, Eigen::Vector2d(x, -1.75), 0.0, wavelength_m, true, planes);
  return set;
}

struct Scenario {
  radio::RadioOptions radio;
  radio::BsArray bs;
  radio::EgoArrayLayout layout;
  radio::MeasurementSynthesizer synth;
  channel::PathSet paths;
  Scenario() : synth(radio, bs, layout) {
    synth.setClock(radio::ClockOffset(3e-9, 0.0));
    paths = carPaths(105.0, bs, layout, radio.wavelength_m());
  }
  radio::Measurements measure(const std::array<radio::BeamPlan, radio::kNumEgoArrays>& plans,
                              const std::array<radio::ReceiveWindow, radio::kNumEgoArrays>& w,
                              std::int64_t step) {
    radio::Measurements m;
    synth.synthesize(paths, plans, w, {step, step * 0.01, 0.0}, &m);
    return m;
  }
};

/// Five paths per array, all four arrays: local directions spread over the sectors, delays
/// 2..20 ns after the first, gains 2e-5 .. 2e-6 (-94 .. -114 dB), so that every array tracks
/// N_est = 5 paths (the benchmark's worst case; in a street scene some arrays see fewer).
channel::PathSet fivePathsPerArray(const radio::BsArray& bs, const radio::EgoArrayLayout& layout) {
  channel::PathSet set;
  const double aod_az[5] = {-40, -10, 15, 35, 55};
  const double aod_el[5] = {-8, -15, -5, -20, -12};
  const double aoa_az[5] = {-50, 30, -15, 60, 5};
  const double aoa_el[5] = {6, -12, 3, -20, 15};
  const double extra_ns[5] = {0, 2.7, 6.1, 11.4, 19.3};
  const double gain[5] = {2e-5, 1.1e-5, 7e-6, 4e-6, 2e-6};
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    for (int l = 0; l < 5; ++l) {
      const double shift = 3.0 * a;  // arrays see slightly different geometry
      const Direction aod =
          radio::globalFromBsLocal(bs, {degToRad(aod_az[l] + shift), degToRad(aod_el[l])});
      const Direction aoa = radio::globalFromEgoLocal(
          layout, a, 0.0, {degToRad(aoa_az[l] - shift), degToRad(aoa_el[l])});
      Path p;
      p.gain = std::polar(gain[l], 0.9 * l + a);
      p.delay_s = 100e-9 + 0.37e-9 * a + extra_ns[l] * 1e-9;
      p.aod_az_rad = aod.az_rad;
      p.aod_el_rad = aod.el_rad;
      p.aoa_az_rad = aoa.az_rad;
      p.aoa_el_rad = aoa.el_rad;
      set[a].push_back(p);
    }
  }
  return set;
}

/// A ChannelTracker after acquisition and a few tracking steps on fivePathsPerArray().
struct TrackingState {
  Scenario scenario;
  ChannelTracker tracker;
  std::int64_t step = 0;
  explicit TrackingState(const ChannelTrackerOptions& options)
      : tracker(options, scenario.radio, scenario.bs, scenario.layout) {
    scenario.paths = fivePathsPerArray(scenario.bs, scenario.layout);
    for (; step < 5; ++step) tracker.step(next());
  }
  radio::Measurements next() {
    return scenario.measure(tracker.nextBeamPlans(), tracker.nextReceiveWindows(), step);
  }
};

void BM_ChannelTrackerStep4Arrays(benchmark::State& state) {
  ChannelTrackerOptions options;
  options.parallel = state.range(0) > 1;
  options.num_threads = static_cast<int>(state.range(0));
  TrackingState ts(options);
  for (auto _ : state) {
    state.PauseTiming();
    const radio::Measurements m = ts.next();  // fresh noise, the beams the tracker asked for
    ++ts.step;
    state.ResumeTiming();
    benchmark::DoNotOptimize(ts.tracker.step(m));
  }
  int detected = 0;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) detected += ts.tracker.estimate(a).num_detected;
  state.counters["detected_paths"] = detected;
  state.counters["births"] = ts.tracker.counters().births;
  state.counters["acquisitions"] = ts.tracker.counters().acquisitions;
}
BENCHMARK(BM_ChannelTrackerStep4Arrays)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// Measurements of the four arrays with tracking beams on the true paths (the strongest
/// N_est), and F-MOMP priors on their nearest supports: a steady tracking step without the
/// acquisition that precedes it.
struct TruthTrackingStep {
  Scenario scenario;
  radio::Measurements meas;
  std::array<std::vector<PathPrior>, radio::kNumEgoArrays> priors;
  explicit TruthTrackingStep(const FMompOptions& options) {
    const FMompGrid grid(options, scenario.radio);
    std::array<radio::BeamPlan, radio::kNumEgoArrays> plans;
    std::array<radio::ReceiveWindow, radio::kNumEgoArrays> windows;
    const double clock_error = scenario.synth.clock().errorAt(0.0);
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      std::vector<radio::PathDirections> dirs;
      const std::vector<Path>& paths = scenario.paths[a];
      double first = 1.0;
      for (const Path& p : paths) first = std::min(first, p.delay_s);
      const double start = std::floor((first + clock_error - 2e-9) / 1e-9) * 1e-9;
      windows[a] = radio::ReceiveWindow::at(start);
      for (const Path& p : paths) {
        const Direction aod = radio::bsLocalFromGlobal(scenario.bs, {p.aod_az_rad, p.aod_el_rad});
        const Direction aoa =
            radio::egoLocalFromGlobal(scenario.layout, a, 0.0, {p.aoa_az_rad, p.aoa_el_rad});
        dirs.push_back({aod, aoa});
        priors[a].push_back({grid.nearestSupport(p.delay_s + clock_error - start, aod, aoa), true});
      }
      priors[a].resize(options.num_paths, priors[a].empty() ? PathPrior{} : priors[a].front());
      plans[a] = radio::BeamPlan::tracking(dirs, scenario.radio.num_measurements,
                                           scenario.radio.num_streams, scenario.bs.shape,
                                           scenario.layout.shape);
    }
    meas = scenario.measure(plans, windows, 1);
  }
};

void BM_FMompArrayStep(benchmark::State& state) {
  const FMompOptions options;
  TruthTrackingStep ts(options);
  const int a = 2;  // right array: faces the BS
  FMomp fmomp(options, ts.scenario.radio);
  ArrayChannelEstimate est;
  for (auto _ : state) {
    fmomp.estimate(ts.meas.arrays[a], ts.meas.sqrt_tx_power, ts.meas.noise_variance_w, ts.priors[a],
                   &est);
    benchmark::DoNotOptimize(est.residual_energy);
  }
  state.counters["detected_paths"] = est.num_detected;
  state.counters["rounds"] = fmomp.lastStats().rounds;
  state.counters["line_fills"] = fmomp.lastStats().line_fills;
}
BENCHMARK(BM_FMompArrayStep)->Unit(benchmark::kMillisecond);

void BM_AcquisitionOneArray(benchmark::State& state) {
  Scenario sc;
  const FMompOptions options;
  FMomp fmomp(options, sc.radio);
  std::array<radio::BeamPlan, radio::kNumEgoArrays> plans;
  plans[2] =
      radio::BeamPlan::initialAccess(sc.radio.num_measurements_acquisition, sc.radio.num_streams,
                                     sc.bs.shape, sc.layout.shape, options.sector);
  std::array<radio::ReceiveWindow, radio::kNumEgoArrays> windows;
  const radio::Measurements m = sc.measure(plans, windows, 0);
  ArrayChannelEstimate est;
  for (auto _ : state) {
    fmomp.acquire(m.arrays[2], m.sqrt_tx_power, m.noise_variance_w, &est);
    benchmark::DoNotOptimize(est.residual_energy);
  }
  state.counters["detected_paths"] = est.num_detected;
  state.counters["rounds"] = fmomp.lastStats().rounds;
  state.counters["line_fills"] = fmomp.lastStats().line_fills;
  state.counters["refinements"] = fmomp.lastStats().refinements;
}
BENCHMARK(BM_AcquisitionOneArray)->Unit(benchmark::kMillisecond);

void BM_AcquisitionStep4Arrays(benchmark::State& state) {
  Scenario sc;
  sc.paths = fivePathsPerArray(sc.bs, sc.layout);
  ChannelTrackerOptions options;
  options.parallel = state.range(0) > 1;
  options.num_threads = static_cast<int>(state.range(0));
  ChannelTracker tracker(options, sc.radio, sc.bs, sc.layout);
  const radio::Measurements m =
      sc.measure(tracker.nextBeamPlans(), tracker.nextReceiveWindows(), 0);
  for (auto _ : state) {
    tracker.reset();
    benchmark::DoNotOptimize(tracker.step(m));
  }
}
BENCHMARK(BM_AcquisitionStep4Arrays)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// --- F-MOMP vs MOMP vs OMP on one reduced problem --------------------------------------------
// 4 x 4 BS, 4 x 4 ego, N_s = 2, Q = 8, N_d = 4, M = 6, angle grid 4 deg, g = 2 (reduced
// dictionaries of 5 atoms per dimension, OMP over their 5^5 product), N_est = 3.

struct SmallProblem : SmallRadioProblem {
  std::vector<Support> truth{{4, 1, -3, 2, 1}, {8, -1, -4, -2, 0}, {6, 0, -2, 1, -1}};
  Support centre{6, 0, -3, 0, 0};
  radio::Measurements meas;
  SmallProblem() {
    radio::MeasurementSynthesizer synth(radio, bs, layout);
    synth.setClock(radio::ClockOffset(0.0, 0.0));
    FMomp f(options, radio, bs.shape, layout.shape);
    channel::PathSet set;
    const std::complex<double> gains[3] = {std::polar(2e-5, 0.1), std::polar(1e-5, 1.0),
                                           std::polar(6e-6, -2.0)};
    for (int l = 0; l < 3; ++l) {
      const Direction aod = radio::globalFromBsLocal(bs, f.grid().aodDirection(truth[l]));
      const Direction aoa =
          radio::globalFromEgoLocal(layout, 0, 0.0, f.grid().aoaDirection(truth[l]));
      Path p;
      p.gain = gains[l];
      p.delay_s = 20e-9 + f.grid().delay_s(truth[l][kDelay]);
      p.aod_az_rad = aod.az_rad;
      p.aod_el_rad = aod.el_rad;
      p.aoa_az_rad = aoa.az_rad;
      p.aoa_el_rad = aoa.el_rad;
      set[0].push_back(p);
    }
    std::vector<radio::PathDirections> dirs;
    for (const Support& j : truth)
      dirs.push_back({f.grid().aodDirection(j), f.grid().aoaDirection(j)});
    std::array<radio::BeamPlan, radio::kNumEgoArrays> plans;
    plans[0] = radio::BeamPlan::tracking(dirs, radio.num_measurements, radio.num_streams, bs.shape,
                                         layout.shape);
    std::array<radio::ReceiveWindow, radio::kNumEgoArrays> windows;
    windows.fill(radio::ReceiveWindow::at(20e-9));
    synth.synthesize(set, plans, windows, {0, 0.0, 0.0}, &meas, nullptr, 1);
  }
};

void BM_SmallFMomp(benchmark::State& state) {
  SmallProblem sp;
  FMomp f(sp.options, sp.radio, sp.bs.shape, sp.layout.shape);
  const std::vector<PathPrior> priors(3, PathPrior{sp.centre, true});
  ArrayChannelEstimate est;
  for (auto _ : state) {
    f.estimate(sp.meas.arrays[0], sp.meas.sqrt_tx_power, sp.meas.noise_variance_w, priors, &est);
    benchmark::DoNotOptimize(est.residual_energy);
  }
}
BENCHMARK(BM_SmallFMomp)->Unit(benchmark::kMicrosecond);

void BM_SmallMomp(benchmark::State& state) {
  SmallProblem sp;
  FMomp f(sp.options, sp.radio, sp.bs.shape, sp.layout.shape);
  MompReference momp(f);
  const std::vector<Support> priors(3, sp.centre);
  for (auto _ : state) {
    const ReferenceEstimate r = momp.estimate(sp.meas.arrays[0], sp.meas.delayed_pilots,
                                              sp.meas.sqrt_tx_power, priors, 2, 2, 4);
    benchmark::DoNotOptimize(r.gains.data());
  }
}
BENCHMARK(BM_SmallMomp)->Unit(benchmark::kMillisecond);

void BM_SmallOmp(benchmark::State& state) {
  SmallProblem sp;
  FMomp f(sp.options, sp.radio, sp.bs.shape, sp.layout.shape);
  Support lo = sp.centre;
  Support hi = sp.centre;
  for (int k = 0; k < kNumDims; ++k) {
    lo[k] -= 2;
    hi[k] += 2;
  }
  OmpReference omp(f, lo, hi);
  for (auto _ : state) {
    const ReferenceEstimate r =
        omp.estimate(sp.meas.arrays[0], sp.meas.delayed_pilots, sp.meas.sqrt_tx_power, 3);
    benchmark::DoNotOptimize(r.gains.data());
  }
  state.counters["atoms"] = static_cast<double>(omp.numAtoms());
}
BENCHMARK(BM_SmallOmp)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace canyon::tracker

BENCHMARK_MAIN();
