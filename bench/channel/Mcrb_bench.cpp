// Time of the misspecified bound of one step (channel/bounds/MisspecifiedBound.h and
// PoseMisspecifiedBound.h, as cosim/loop/MisspecifiedMetrics computes it every N steps): 4 ego
// arrays with 20 true paths each (gains within 26 dB, a LOS and first-order paths), the model
// N_est = 5 paths, M = 40 (tracking). Without the F-MOMP start (the run adds one F-MOMP
// tracking step per array on mu_bar, ~ the receiver's F-MOMP time). The main() is
// Tracer_bench.cpp's BENCHMARK_MAIN().
#include <array>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Core>

#include "channel/Path.h"
#include "channel/bounds/ChannelFisher.h"
#include "channel/bounds/MisspecifiedBound.h"
#include "channel/bounds/PoseMisspecifiedBound.h"
#include "channel/radio/BeamPlan.h"
#include "channel/radio/Constants.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/ReceiveWindow.h"
#include "channel/radio/Ura.h"
#include "channel/synthesis/MeasurementSynthesizer.h"

namespace {

using canyon::degToRad;
using canyon::kPi;
using canyon::kSpeedOfLight_mps;
using namespace canyon::radio;

void BM_McrbStep(benchmark::State& state) {
  const int num_paths = static_cast<int>(state.range(0));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  canyon::channel::PathSet paths;
  std::array<BeamPlan, kNumEgoArrays> plans;
  std::array<ReceiveWindow, kNumEgoArrays> windows;
  std::array<double, kNumEgoArrays> window_start{};
  const RadioOptions radio;
  const EgoArrayLayout layout;
  const BsArray bs;
  const Eigen::Vector2d center(100.0, -1.75);
  for (int a = 0; a < kNumEgoArrays; ++a) {
    const Eigen::Vector3d d = layout.worldPosition(a, center, 0.0) - bs.position_world_m;
    std::vector<PathDirections> estimates;
    for (int l = 0; l < num_paths; ++l) {
      canyon::channel::Path p;
      p.gain = std::polar(1e-6 * (l == 0 ? 1.0 : 0.05 + 0.3 * u(rng)), 2.0 * kPi * u(rng));
      if (l == 0) {  // the LOS from the geometry
        p.delay_s = d.norm() / kSpeedOfLight_mps;
        p.aod_az_rad = std::atan2(d.y(), d.x());
        p.aod_el_rad = std::asin(d.z() / d.norm());
        p.aoa_az_rad = std::atan2(-d.y(), -d.x());
        p.aoa_el_rad = -p.aod_el_rad;
      } else {
        p.delay_s = d.norm() / kSpeedOfLight_mps + 20e-9 * u(rng);
        p.aod_az_rad = kPi / 2.0 + degToRad(-60.0 + 120.0 * u(rng));
        p.aod_el_rad = degToRad(-25.0 + 20.0 * u(rng));
        p.aoa_az_rad = wrapToPi(2.0 * kPi * u(rng));
        p.aoa_el_rad = degToRad(-20.0 + 40.0 * u(rng));
        p.order = 2;
      }
      paths[a].push_back(p);
      if (l < 5)
        estimates.push_back({bsLocalFromGlobal(bs, {p.aod_az_rad, p.aod_el_rad}),
                             egoLocalFromGlobal(layout, a, 0.0, {p.aoa_az_rad, p.aoa_el_rad})});
    }
    plans[a] = BeamPlan::tracking(estimates, 40, radio.num_streams, bs.shape, layout.shape);
    window_start[a] = std::floor(paths[a][0].delay_s / 1e-9 - 2.0) * 1e-9;
    windows[a] = ReceiveWindow::at(window_start[a]);
  }
  RadioOptions quiet = radio;
  quiet.clock_offset_initial_sd_s = 0.0;
  quiet.clock_drift_ppm = 0.0;
  MeasurementSynthesizer synth(quiet, bs, layout);
  Measurements m;
  synth.synthesize(paths, plans, windows, {0, 0.0, 0.0}, &m);
  const canyon::bounds::MisspecifiedBoundCalculator calc(radio);
  const int eigen_threads = Eigen::nbThreads();
  Eigen::setNbThreads(1);
  int iterations = 0;
  for (auto _ : state) {
    std::array<canyon::bounds::ArrayMisspecifiedBound, kNumEgoArrays> ch;
    for (int a = 0; a < kNumEgoArrays; ++a)
      ch[static_cast<std::size_t>(a)] = calc.compute(
          canyon::bounds::ChannelFisher::localPaths(paths[a], a, 0.0, window_start[a], bs, layout),
          {}, m.arrays[static_cast<std::size_t>(a)], m);
    const canyon::bounds::PoseMisspecifiedBound p = canyon::bounds::poseMisspecifiedBound(
        ch, window_start, paths, center, 0.0, 0.0, bs, layout);
    iterations = p.iterations;
    benchmark::DoNotOptimize(p.lb_position_m);
  }
  Eigen::setNbThreads(eigen_threads);
  state.counters["pose_gn_iterations"] = iterations;
}
BENCHMARK(BM_McrbStep)->Arg(12)->Arg(20)->Unit(benchmark::kMillisecond);

}  // namespace
