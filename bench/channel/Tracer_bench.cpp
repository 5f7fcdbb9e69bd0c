// One ray-tracing step of the default scenario: canyon buildings, the default BS, the ego on
// the 60 km/h lane (y = -1.75 m) at x = 130 m, heading 0, with synthetic traffic (seeded, 20 %
// trucks) on the four lanes. Counters: paths per array and BS images per step.
#include <algorithm>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "channel/raytrace/ImageMethodTracer.h"
#include "channel/raytrace/SceneLoader.h"
#include "channel/sources/SyntheticTraffic.h"

namespace {

using canyon::channel::ImageMethodTracer;
using canyon::channel::ImageMethodTracerOptions;
using canyon::channel::PathSet;
using canyon::channel::TrafficSnapshot;

const canyon::channel::Scene& canyonScene() {
  static const canyon::channel::Scene scene = canyon::channel::loadScene(
      std::string(CANYON_SOURCE_DIR) + "/scenarios/urban_canyon/canyon.poly.xml");
  return scene;
}

TrafficSnapshot defaultSnapshot(int vehicles, std::uint32_t seed = 1, double ego_x = 130.0) {
  canyon::channel::SyntheticTrafficOptions traffic;
  traffic.num_vehicles = vehicles;
  traffic.seed = seed;
  canyon::channel::EgoPose ego;
  ego.center_world_m = Eigen::Vector2d(ego_x, -1.75);
  return canyon::channel::makeSyntheticTraffic(traffic, ego);
}

void reportCounters(benchmark::State& state, const ImageMethodTracer& tracer) {
  const canyon::channel::TraceStats& s = tracer.lastStats();
  int paths = 0, nodes = 0;
  for (const auto& per_array : s.paths)
    for (int n : per_array) paths += n;
  for (int n : s.image_nodes) nodes += n;
  state.counters["paths_per_array"] = paths / 4.0;
  state.counters["images"] = nodes;
  state.counters["faces"] = s.faces;
}

// Args: order, threads, vehicles.
void BM_TraceStep(benchmark::State& state) {
  ImageMethodTracerOptions options;
  options.max_order = static_cast<int>(state.range(0));
  options.num_threads = static_cast<int>(state.range(1));
  ImageMethodTracer tracer(canyonScene(), canyon::radio::BsArray{}, canyon::radio::EgoArrayLayout{},
                           options);
  const TrafficSnapshot snap = defaultSnapshot(static_cast<int>(state.range(2)));
  PathSet paths;
  tracer.paths(snap, &paths);  // warm-up: buffers reach their size
  for (auto _ : state) {
    tracer.paths(snap, &paths);
    benchmark::DoNotOptimize(paths[0].data());
  }
  state.counters["vehicles"] = static_cast<double>(snap.others.size());
  reportCounters(state, tracer);
}
BENCHMARK(BM_TraceStep)
    ->ArgNames({"order", "threads", "vehicles"})
    ->Args({0, 1, 50})
    ->Args({1, 1, 50})
    ->Args({2, 1, 50})
    ->Args({3, 1, 50})
    ->Args({1, 2, 50})
    ->Args({2, 2, 50})
    ->Args({3, 2, 50})
    ->Args({2, 1, 0})
    ->Args({2, 1, 25})
    ->Args({2, 1, 100})
    ->Args({2, 1, 200})
    ->Unit(benchmark::kMicrosecond);

// Diffuse scattering and edge diffraction on top of specular order 2. Args: diffuse, diffraction,
// vehicles, tile size in cm, paths kept per array of each kind (0: the options' defaults 32 /
// 16; 12 in scenarios/urban_canyon/default.ini). Counters: paths per array, static tiles and
// illuminations.
void BM_TraceStepFeatures(benchmark::State& state) {
  ImageMethodTracerOptions options;
  options.max_order = 2;
  options.num_threads = 1;
  options.diffuse = state.range(0) != 0;
  options.diffraction = state.range(1) != 0;
  options.tile_size_m = 0.01 * static_cast<double>(state.range(3));
  if (state.range(4) > 0) {
    options.diffuse_max_paths = static_cast<int>(state.range(4));
    options.diffraction_max_paths = static_cast<int>(state.range(4));
  }
  ImageMethodTracer tracer(canyonScene(), canyon::radio::BsArray{}, canyon::radio::EgoArrayLayout{},
                           options);
  const TrafficSnapshot snap = defaultSnapshot(static_cast<int>(state.range(2)));
  PathSet paths;
  tracer.paths(snap, &paths);
  for (auto _ : state) {
    tracer.paths(snap, &paths);
    benchmark::DoNotOptimize(paths[0].data());
  }
  state.counters["vehicles"] = static_cast<double>(snap.others.size());
  int total = 0;
  for (const auto& p : paths) total += static_cast<int>(p.size());
  state.counters["paths_per_array"] = total / 4.0;
  if (const auto* d = tracer.diffuseScatterer()) {
    state.counters["static_tiles"] = d->numStaticTiles();
    state.counters["illuminations"] = d->numStaticIlluminations();
    state.counters["vehicle_illuminations"] = d->numVehicleIlluminations();
  }
}
BENCHMARK(BM_TraceStepFeatures)
    ->ArgNames({"diffuse", "diffraction", "vehicles", "tile_cm", "kept"})
    ->Args({0, 0, 50, 100, 0})
    ->Args({1, 0, 50, 100, 0})
    ->Args({0, 1, 50, 100, 0})
    ->Args({1, 1, 0, 100, 0})
    ->Args({1, 1, 25, 100, 0})
    ->Args({1, 1, 50, 100, 0})
    ->Args({1, 1, 50, 50, 0})
    ->Args({1, 1, 50, 200, 0})
    ->Args({1, 1, 50, 150, 0})
    ->Args({1, 1, 25, 150, 12})
    ->Args({1, 1, 50, 150, 12})
    ->Unit(benchmark::kMicrosecond);

// Construction with diffuse on (static tiles, BS-side visibility, two-hop illuminations), per
// tile size in cm: paid once per run.
void BM_DiffuseSetup(benchmark::State& state) {
  ImageMethodTracerOptions options;
  options.diffuse = true;
  options.tile_size_m = 0.01 * static_cast<double>(state.range(0));
  for (auto _ : state) {
    ImageMethodTracer tracer(canyonScene(), canyon::radio::BsArray{},
                             canyon::radio::EgoArrayLayout{}, options);
    benchmark::DoNotOptimize(&tracer);
  }
}
BENCHMARK(BM_DiffuseSetup)
    ->ArgName("tile_cm")
    ->Arg(50)
    ->Arg(100)
    ->Arg(200)
    ->Unit(benchmark::kMillisecond);

// Paths per array over 40 steps (ego x = 100..178 m, fresh traffic each step): the median.
void BM_PathCountSweep(benchmark::State& state) {
  ImageMethodTracerOptions options;
  options.max_order = static_cast<int>(state.range(0));
  options.num_threads = 1;
  ImageMethodTracer tracer(canyonScene(), canyon::radio::BsArray{}, canyon::radio::EgoArrayLayout{},
                           options);
  std::vector<TrafficSnapshot> snaps;
  for (int i = 0; i < 40; ++i)
    snaps.push_back(defaultSnapshot(50, static_cast<std::uint32_t>(i + 1), 100.0 + 2.0 * i));
  PathSet paths;
  std::vector<int> counts;
  for (auto _ : state) {
    counts.clear();
    for (const TrafficSnapshot& snap : snaps) {
      tracer.paths(snap, &paths);
      for (const auto& p : paths) counts.push_back(static_cast<int>(p.size()));
    }
  }
  std::sort(counts.begin(), counts.end());
  state.counters["median_paths_per_array"] = counts[counts.size() / 2];
  state.counters["min_paths_per_array"] = counts.front();
  state.counters["max_paths_per_array"] = counts.back();
  state.counters["us_per_step"] = benchmark::Counter(
      static_cast<double>(snaps.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PathCountSweep)->ArgName("order")->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
