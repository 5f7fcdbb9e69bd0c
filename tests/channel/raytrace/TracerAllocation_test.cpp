// No heap allocation in a traced step once the tracer's buffers have grown: every global
// operator new of this test binary is counted while a trace runs. (Eigen's fixed-size types
// never allocate; the tracer uses no dynamic Eigen types. OpenMP's own runtime allocates with
// malloc outside this count, only when its thread pool is created.)
#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>
#include <string>

#include <gtest/gtest.h>

#include "channel/raytrace/ImageMethodTracer.h"
#include "channel/raytrace/SceneLoader.h"
#include "channel/sources/SyntheticTraffic.h"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};

void* countedAlloc(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* countedAlignedAlloc(std::size_t n, std::align_val_t al) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  const std::size_t a = static_cast<std::size_t>(al);
  if (void* p = std::aligned_alloc(a, (n + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t n) {
  return countedAlloc(n);
}
void* operator new[](std::size_t n) {
  return countedAlloc(n);
}
void* operator new(std::size_t n, std::align_val_t a) {
  return countedAlignedAlloc(n, a);
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return countedAlignedAlloc(n, a);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}

namespace canyon::channel {
namespace {

long allocationsDuring(ImageMethodTracer* tracer, const TrafficSnapshot& snap, PathSet* out) {
  g_allocations = 0;
  g_counting = true;
  tracer->paths(snap, out);
  g_counting = false;
  return g_allocations.load();
}

TEST(TracerAllocation, NoAllocationOnceWarm) {
  const Scene scene =
      loadScene(std::string(CANYON_SOURCE_DIR) + "/scenarios/urban_canyon/canyon.poly.xml");
  for (int threads : {1, 2}) {
    for (int order : {1, 2, 3}) {
      ImageMethodTracerOptions o;
      o.max_order = order;
      o.num_threads = threads;
      ImageMethodTracer tracer(scene, radio::BsArray{}, radio::EgoArrayLayout{}, o);
      SyntheticTrafficOptions traffic;
      EgoPose ego;
      ego.center_world_m = Eigen::Vector2d(130.0, -1.75);
      TrafficSnapshot snap = makeSyntheticTraffic(traffic, ego);
      PathSet out;
      // Warm-up: buffers grow to this scene's needs.
      tracer.paths(snap, &out);
      tracer.paths(snap, &out);
      EXPECT_EQ(allocationsDuring(&tracer, snap, &out), 0)
          << "order " << order << ", " << threads << " threads";
      ASSERT_GT(out[0].size(), 0u);
      // Another step (every vehicle moved 0.15 m, the ego 0.17 m) may grow the buffers once;
      // after both have been seen, neither allocates.
      TrafficSnapshot next = snap;
      for (VehicleBox& v : next.others) v.center_world_m.x() += 0.15;
      next.ego.center_world_m.x() += 0.17;
      tracer.paths(next, &out);
      EXPECT_EQ(allocationsDuring(&tracer, snap, &out), 0) << "order " << order;
      EXPECT_EQ(allocationsDuring(&tracer, next, &out), 0) << "order " << order;
      // The counter works: fresh output vectors must allocate.
      PathSet fresh;
      EXPECT_GT(allocationsDuring(&tracer, next, &fresh), 0);
    }
  }
}

TEST(TracerAllocation, NoAllocationOnceWarmWithDiffuseAndDiffraction) {
  const Scene scene =
      loadScene(std::string(CANYON_SOURCE_DIR) + "/scenarios/urban_canyon/canyon.poly.xml");
  ImageMethodTracerOptions o;
  o.diffuse = true;
  o.diffraction = true;
  ImageMethodTracer tracer(scene, radio::BsArray{}, radio::EgoArrayLayout{}, o);
  SyntheticTrafficOptions traffic;
  EgoPose ego;
  ego.center_world_m = Eigen::Vector2d(130.0, -1.75);
  const TrafficSnapshot snap = makeSyntheticTraffic(traffic, ego);
  TrafficSnapshot next = snap;
  for (VehicleBox& v : next.others) v.center_world_m.x() += 0.15;
  next.ego.center_world_m.x() += 0.17;
  PathSet out;
  tracer.paths(snap, &out);
  tracer.paths(next, &out);
  EXPECT_EQ(allocationsDuring(&tracer, snap, &out), 0);
  EXPECT_EQ(allocationsDuring(&tracer, next, &out), 0);
  std::size_t diffuse = 0;
  for (const Path& p : out[0])
    diffuse += p.interactions[static_cast<std::size_t>(std::max(p.order - 1, 0))].mechanism ==
                       InteractionKind::kDiffuse
                   ? 1
                   : 0;
  EXPECT_GT(diffuse, 0u);
}

}  // namespace
}  // namespace canyon::channel
