// No heap allocation in an F-MOMP tracking step after warm-up: checked with Eigen's
// EIGEN_RUNTIME_NO_MALLOC guard (tracker/fmomp/FMomp.cpp defines it too, so Eigen's own allocations
// inside the library are guarded; its check is an eigen_assert, active in builds without
// NDEBUG) and, in every build, with a count of every malloc-family call of the process (this
// executable interposes malloc, calloc, realloc and the aligned variants; not under sanitizers,
// which interpose them themselves).
#define EIGEN_RUNTIME_NO_MALLOC

#include <array>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "channel/Path.h"
#include "channel/radio/BeamPlan.h"
#include "channel/radio/Constants.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/ReceiveWindow.h"
#include "channel/radio/Ura.h"
#include "channel/synthesis/ClockOffset.h"
#include "channel/synthesis/MeasurementSynthesizer.h"
#include "tracker/fmomp/FMomp.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define CANYON_COUNT_MALLOC 0
#else
#define CANYON_COUNT_MALLOC 1
#endif

#if CANYON_COUNT_MALLOC
namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
void countAllocation() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* ptr, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);

void* malloc(std::size_t size) {
  countAllocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  countAllocation();
  return __libc_calloc(count, size);
}
void* realloc(void* ptr, std::size_t size) {
  countAllocation();
  return __libc_realloc(ptr, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  countAllocation();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  countAllocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  countAllocation();
  *out = __libc_memalign(alignment, size);
  return *out != nullptr ? 0 : ENOMEM;
}
}
#endif

namespace canyon::tracker {
namespace {

using channel::Path;
using radio::Direction;

/// Allocations made by `f` (-1 when not countable in this build), with Eigen's guard off.
template <typename F>
long allocationsDuring(F&& f) {
  Eigen::internal::set_is_malloc_allowed(false);
#if CANYON_COUNT_MALLOC
  g_allocations = 0;
  g_counting = true;
#endif
  f();
#if CANYON_COUNT_MALLOC
  g_counting = false;
#endif
  Eigen::internal::set_is_malloc_allowed(true);
#if CANYON_COUNT_MALLOC
  return g_allocations.load();
#else
  return -1;
#endif
}

struct Scene {
  radio::RadioOptions radio;
  radio::BsArray bs;
  radio::EgoArrayLayout layout;
  FMompOptions options;
  std::vector<PathPrior> priors;
  radio::Measurements meas;
};

/// Four paths on array 0, measured with tracking beams on them; priors near their supports.
Scene makeScene() {
  Scene sc;
  radio::MeasurementSynthesizer synth(sc.radio, sc.bs, sc.layout);
  synth.setClock(radio::ClockOffset(0.0, 0.0));
  const FMompGrid grid(sc.options, sc.radio);
  const std::vector<Support> supports{{12, -120, -40, 80, 40},
                                      {30, 60, -60, -100, -50},
                                      {52, 150, -20, 200, 20},
                                      {75, -20, -90, -220, -80}};
  channel::PathSet set;
  std::vector<radio::PathDirections> dirs;
  for (std::size_t l = 0; l < supports.size(); ++l) {
    const Support& j = supports[l];
    const Direction aod = radio::globalFromBsLocal(sc.bs, grid.aodDirection(j));
    const Direction aoa = radio::globalFromEgoLocal(sc.layout, 0, 0.0, grid.aoaDirection(j));
    Path p;
    p.gain = std::polar(2e-5 / (1.0 + l), 0.5 * l);
    p.delay_s = 30e-9 + grid.delay_s(j[kDelay]) + 0.07e-9;
    p.aod_az_rad = aod.az_rad;
    p.aod_el_rad = aod.el_rad;
    p.aoa_az_rad = aoa.az_rad;
    p.aoa_el_rad = aoa.el_rad;
    set[0].push_back(p);
    dirs.push_back({grid.aodDirection(j), grid.aoaDirection(j)});
    Support prior = j;
    prior[kAodAz] += 2;
    prior[kAoaEl] -= 3;
    sc.priors.push_back({prior, true});
  }
  std::array<radio::BeamPlan, radio::kNumEgoArrays> plans;
  plans[0] = radio::BeamPlan::tracking(dirs, sc.radio.num_measurements, sc.radio.num_streams,
                                       sc.bs.shape, sc.layout.shape);
  std::array<radio::ReceiveWindow, radio::kNumEgoArrays> windows;
  windows.fill(radio::ReceiveWindow::at(30e-9));
  EXPECT_TRUE(synth.synthesize(set, plans, windows, {1, 0.0, 0.0}, &sc.meas, nullptr, 1));
  return sc;
}

TEST(FMompAllocationTest, TheCounterSeesAllocations) {
  // A std::vector (not Eigen: its guard would assert in debug builds) inside the region.
  std::vector<double>* v = nullptr;
  const long allocations = allocationsDuring([&] { v = new std::vector<double>(100, 1.0); });
  delete v;
  if (allocations >= 0) {
    EXPECT_GE(allocations, 2);
  }
}

TEST(FMompAllocationTest, TrackingStepDoesNotAllocateAfterWarmUp) {
  Scene sc = makeScene();
  sc.priors.resize(sc.options.num_paths, sc.priors.front());  // every slot tracked
  FMomp fmomp(sc.options, sc.radio);
  ArrayChannelEstimate est;
  const radio::ArrayMeasurements& m = sc.meas.arrays[0];
  fmomp.estimate(m, sc.meas.sqrt_tx_power, sc.meas.noise_variance_w, sc.priors, &est);  // warm-up
  const long allocations = allocationsDuring(
      [&] { fmomp.estimate(m, sc.meas.sqrt_tx_power, sc.meas.noise_variance_w, sc.priors, &est); });
  std::printf("allocations in a tracking step after warm-up: %ld\n", allocations);
  EXPECT_LE(allocations, 0);
  EXPECT_EQ(est.status, FMompStatus::kOk);
  EXPECT_EQ(est.num_detected, 4);
}

TEST(FMompAllocationTest, StepWithABirthSearchDoesNotAllocateAfterWarmUp) {
  Scene sc = makeScene();  // 4 priors: slot 5 is searched
  FMomp fmomp(sc.options, sc.radio);
  ArrayChannelEstimate est;
  const radio::ArrayMeasurements& m = sc.meas.arrays[0];
  fmomp.estimate(m, sc.meas.sqrt_tx_power, sc.meas.noise_variance_w, sc.priors, &est);
  const long allocations = allocationsDuring(
      [&] { fmomp.estimate(m, sc.meas.sqrt_tx_power, sc.meas.noise_variance_w, sc.priors, &est); });
  std::printf("allocations in a step with a birth search after warm-up: %ld\n", allocations);
  EXPECT_LE(allocations, 0);
  EXPECT_EQ(fmomp.lastStats().searches, 1);
}

}  // namespace
}  // namespace canyon::tracker
