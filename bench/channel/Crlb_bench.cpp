// Time of the per-step Cramer-Rao bound (channel/bounds/StepBound.h): 4 ego arrays, 12 or 24
// paths each (gains within 21 dB; the counter paths_kept says how many the 40 dB cut in the
// beamed energy and max_paths = 12 keep; the default run has 20-25 paths per array), full-size
// arrays, M = 40 (tracking) or 160 (acquisition). Arguments: M, paths per array. The main() is
// Tracer_bench.cpp's BENCHMARK_MAIN().
#include <array>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Core>

#include "channel/Path.h"
#include "channel/bounds/StepBound.h"
#include "channel/radio/BeamPlan.h"
#include "channel/radio/Constants.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/ReceiveWindow.h"
#include "channel/radio/Ura.h"
#include "channel/synthesis/MeasurementSynthesizer.h"

namespace {

using canyon::degToRad;
using canyon::kPi;
using namespace canyon::radio;

void BM_CrlbStep(benchmark::State& state) {
  const int num_measurements = static_cast<int>(state.range(0));
  const int num_paths = static_cast<int>(state.range(1));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  canyon::channel::PathSet paths;
  std::array<BeamPlan, kNumEgoArrays> plans;
  std::array<ReceiveWindow, kNumEgoArrays> windows;
  const RadioOptions radio;
  const EgoArrayLayout layout;
  const BsArray bs;
  const Eigen::Vector2d center(100.0, -1.75);
  for (int a = 0; a < kNumEgoArrays; ++a) {
    std::vector<PathDirections> estimates;
    for (int l = 0; l < num_paths; ++l) {
      canyon::channel::Path p;
      p.gain = std::polar(1e-6 * (0.1 + u(rng)), 2.0 * kPi * u(rng));
      p.delay_s = 60e-9 + 25e-9 * u(rng);
      p.aod_az_rad = kPi / 2.0 + degToRad(-60.0 + 120.0 * u(rng));
      p.aod_el_rad = degToRad(-25.0 + 20.0 * u(rng));
      p.aoa_az_rad = wrapToPi(2.0 * kPi * u(rng));
      p.aoa_el_rad = degToRad(-20.0 + 40.0 * u(rng));
      p.order = l % 3;
      paths[a].push_back(p);
      if (l < 5)
        estimates.push_back({bsLocalFromGlobal(bs, {p.aod_az_rad, p.aod_el_rad}),
                             egoLocalFromGlobal(layout, a, 0.0, {p.aoa_az_rad, p.aoa_el_rad})});
    }
    plans[a] =
        BeamPlan::tracking(estimates, num_measurements, radio.num_streams, bs.shape, layout.shape);
    windows[a] = ReceiveWindow::at(58e-9);
  }
  RadioOptions quiet = radio;
  quiet.clock_offset_initial_sd_s = 0.0;
  quiet.clock_drift_ppm = 0.0;
  MeasurementSynthesizer synth(quiet, bs, layout);
  Measurements m;
  synth.synthesize(paths, plans, windows, {0, 0.0, 0.0}, &m);
  const canyon::bounds::StepBoundCalculator crlb(radio, bs, layout);
  const int eigen_threads = Eigen::nbThreads();
  Eigen::setNbThreads(1);
  for (auto _ : state) {
    const canyon::bounds::StepBound b = crlb.compute(m, paths, center, 0.0, 0.0);
    benchmark::DoNotOptimize(b.pose.position_m);
  }
  Eigen::setNbThreads(eigen_threads);
  int kept = 0;
  for (const auto& ch : crlb.lastChannels()) kept += static_cast<int>(ch.paths.size());
  state.counters["paths_kept"] = kept;
}
BENCHMARK(BM_CrlbStep)
    ->Args({40, 12})
    ->Args({160, 12})
    ->Args({40, 24})
    ->Unit(benchmark::kMillisecond);

}  // namespace
