// Benchmarks of the localization stages (no main: bench_tracker's BENCHMARK_MAIN is in
// FMomp_bench.cpp). Paths are built geometrically here (LOS, wall y = +6, ground) for the four
// roof arrays, with a little noise, as F-MOMP would deliver them.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "tracker/filters/Ekf.h"
#include "tracker/filters/Ukf.h"
#include "tracker/localization/FusedPose.h"
#include "tracker/localization/OrientationCompensation.h"
#include "tracker/localization/PathSelection.h"
#include "tracker/localization/WlsLocalizer.h"

namespace canyon::tracker {
namespace {

LocalizationPath benchPath(const LocalizationGeometry& g, int array, double heading,
                           const Eigen::Vector3d& to_scatterer_from_array,
                           const Eigen::Vector3d& to_scatterer_from_bs, double length,
                           double clock_error_s, double amplitude) {
  LocalizationPath p;
  p.array = array;
  p.gain_abs = amplitude;
  p.delay_rx_s = length / kSpeedOfLight_mps + clock_error_s;
  p.aoa_array_local =
      radio::egoLocalFromGlobal(g.ego, array, heading, directionOf(to_scatterer_from_array));
  p.aod_bs_local = radio::bsLocalFromGlobal(g.bs, directionOf(to_scatterer_from_bs));
  return p;
}

// LOS, wall y = +6 and ground reflections of all four arrays (about 12 paths).
std::vector<LocalizationPath> benchPaths(const LocalizationGeometry& g,
                                         const Eigen::Vector2d& centre, double heading,
                                         double clock_error_s, std::mt19937_64* rng) {
  std::normal_distribution<double> noise(0.0, degToRad(0.5));
  std::vector<LocalizationPath> out;
  const Eigen::Vector3d r_b = g.bs.position_world_m;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const Eigen::Vector3d r_a = g.ego.worldPosition(a, centre, heading);
    const Eigen::Vector3d d = r_a - r_b;
    out.push_back(benchPath(g, a, heading, -d, d, d.norm(), clock_error_s, 1e-5));
    // Mirror images of the BS in the wall y = +6 and in the ground z = 0.
    const Eigen::Vector3d images[2] = {Eigen::Vector3d(r_b.x(), 12.0 - r_b.y(), r_b.z()),
                                       Eigen::Vector3d(r_b.x(), r_b.y(), -r_b.z())};
    const double plane[2] = {6.0, 0.0};
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d& im = images[k];
      const int axis = k == 0 ? 1 : 2;
      const double s = (plane[k] - im(axis)) / (r_a(axis) - im(axis));
      if (!(s > 0.0 && s < 1.0)) continue;
      const Eigen::Vector3d at = im + s * (r_a - im);
      out.push_back(
          benchPath(g, a, heading, at - r_a, at - r_b, (r_a - im).norm(), clock_error_s, 3e-6));
    }
  }
  for (LocalizationPath& p : out) {
    p.aoa_array_local.az_rad += noise(*rng);
    p.aod_bs_local.el_rad += noise(*rng);
  }
  return out;
}

void BM_WlsSolveFused(benchmark::State& state) {
  const LocalizationGeometry g;
  std::mt19937_64 rng(1);
  const std::vector<LocalizationPath> paths =
      benchPaths(g, Eigen::Vector2d(95.0, -1.75), 0.02, 5e-9, &rng);
  const CompensationResult comp =
      compensateOrientation(paths, OrientationInput::estimated(0.02), g);
  const WlsLocalizer wls(g);
  for (auto _ : state) {
    WlsFix fix = wls.solve(comp.paths);
    benchmark::DoNotOptimize(fix);
  }
  state.counters["paths"] = static_cast<double>(comp.paths.size());
}
BENCHMARK(BM_WlsSolveFused);

void BM_SingleShotStep(benchmark::State& state) {
  const LocalizationGeometry g;
  std::mt19937_64 rng(2);
  const std::vector<LocalizationPath> paths =
      benchPaths(g, Eigen::Vector2d(95.0, -1.75), 0.02, 5e-9, &rng);
  SingleShotLocalizer ssl(g);
  double t = 0.0;
  for (auto _ : state) {
    SingleShotResult r = ssl.step(t, paths, OrientationInput::estimated(0.02));
    benchmark::DoNotOptimize(r);
    t += 0.01;
  }
}
BENCHMARK(BM_SingleShotStep);

// The fused pose (FusedPose.h) on the same paths (0.5 deg noise: several paths fail the
// 0.1 deg chi-square test and are removed and re-solved), started 0.3 m / 0.5 deg / 0.3 m of
// clock off as from the previous step.
void BM_FusedPoseSolve(benchmark::State& state) {
  const LocalizationGeometry g;
  std::mt19937_64 rng(3);
  const std::vector<LocalizationPath> paths =
      benchPaths(g, Eigen::Vector2d(95.0, -1.75), 0.02, 5e-9, &rng);
  const FusedPoseEstimator fused(g);
  FusedStart start;
  start.position_m = Eigen::Vector2d(95.3, -1.6);
  start.heading_rad = 0.02 + degToRad(0.5);
  start.c_t_off_m = -5e-9 * kSpeedOfLight_mps + 0.3;
  int iterations = 0, rejected = 0;
  for (auto _ : state) {
    FusedPoseEstimate e = fused.solve(paths, start);
    iterations = e.summary.iterations;
    rejected = static_cast<int>(e.rejected.size());
    benchmark::DoNotOptimize(e);
  }
  state.counters["paths"] = static_cast<double>(paths.size());
  state.counters["iterations"] = iterations;
  state.counters["rejected"] = rejected;
}
BENCHMARK(BM_FusedPoseSolve);

void BM_EkfStep(benchmark::State& state) {
  PoseEkf ekf;
  ekf.initialize(Eigen::Vector2d(50.0, -1.75), EkfPrior{});
  Eigen::Vector2d fix(50.0, -1.75);
  for (auto _ : state) {
    ekf.predict(0.01);
    fix.x() += 0.167;
    benchmark::DoNotOptimize(ekf.update(fix));
  }
}
BENCHMARK(BM_EkfStep);

void BM_UkfStep(benchmark::State& state) {
  const LocalizationGeometry g;
  std::mt19937_64 rng(3);
  const std::vector<LocalizationPath> paths =
      benchPaths(g, Eigen::Vector2d(95.0, -1.75), 0.02, 5e-9, &rng);
  BaderUkf ukf(g);
  UkfPrior prior;
  prior.position_m = Eigen::Vector2d(95.0, -1.75);
  prior.heading_rad = 0.02;
  prior.c_t_off_m = -kSpeedOfLight_mps * 5e-9;
  Odometry odo;
  odo.speed_mps = 0.0;
  for (auto _ : state) {
    ukf.initialize(prior);  // keep the state stationary: the same paths every iteration
    ukf.predict(0.01, odo);
    ukf.updateOdometry(odo);
    UkfUpdateReport r = ukf.updatePaths(paths);
    benchmark::DoNotOptimize(r);
  }
  state.counters["paths"] = static_cast<double>(paths.size());
}
BENCHMARK(BM_UkfStep);

}  // namespace
}  // namespace canyon::tracker
