// BackLobeResolver: a path from behind an array, reported at its mirror image, is mirrored back
// when the opposite array receives it through its front lobe; nothing else changes.
#include <gtest/gtest.h>

#include <cmath>

#include "tracker/fmomp/BackLobeResolver.h"

namespace canyon::tracker {
namespace {

constexpr int kFront = 0, kBack = 1, kRight = 2, kLeft = 3;

/// A detected path as array `array` of the default layout would report it for a wave arriving
/// from vehicle-frame azimuth `vehicle_az_rad` (mirrored into the front half-space when it
/// comes from behind the array, as a planar array must).
PathEstimate seenBy(int array, double vehicle_az_rad, double gain_abs, double delay_s,
                    const radio::Direction& aod) {
  const radio::EgoArrayLayout layout;
  double local = radio::wrapToPi(vehicle_az_rad - layout.arrays[array].boresight_yaw_vehicle_rad);
  if (std::abs(local) > kPi / 2.0) local = radio::wrapToPi(kPi - local);
  PathEstimate p;
  p.detected = true;
  p.gain = gain_abs;
  p.delay_rx_s = delay_s;
  p.aoa_local = {local, 0.05};
  p.aod_local = aod;
  return p;
}

void add(ArrayChannelEstimate* e, const PathEstimate& p) {
  e->paths.push_back(p);
  e->z.conservativeResize(static_cast<Eigen::Index>(e->paths.size()), kZColumns);
  e->z.row(e->z.rows() - 1) << std::abs(p.gain), p.delay_rx_s, p.aoa_local.az_rad,
      p.aoa_local.el_rad, p.aod_local.az_rad, p.aod_local.el_rad;
}

TEST(BackLobeResolver, OppositeArraysOfTheDefaultLayout) {
  const radio::EgoArrayLayout layout;
  EXPECT_EQ(oppositeArray(layout, kFront), kBack);
  EXPECT_EQ(oppositeArray(layout, kBack), kFront);
  EXPECT_EQ(oppositeArray(layout, kRight), kLeft);
  EXPECT_EQ(oppositeArray(layout, kLeft), kRight);
}

TEST(BackLobeResolver, MirrorsTheWeakImageBehindAnArray) {
  const radio::EgoArrayLayout layout;
  std::array<ArrayChannelEstimate, radio::kNumEgoArrays> e;
  const double from = degToRad(150.0);  // behind the front array, in front of the back one
  const radio::Direction aod{degToRad(20.0), degToRad(-8.0)};
  add(&e[kFront], seenBy(kFront, from, 1e-6, 80e-9, aod));
  add(&e[kBack], seenBy(kBack, from, 3e-5, 70e-9, {aod.az_rad + degToRad(4.0), aod.el_rad}));
  ASSERT_NEAR(e[kFront].paths[0].aoa_local.az_rad, degToRad(30.0), 1e-12);  // the mirror image

  EXPECT_EQ(resolveBackLobes(layout, BackLobeOptions{}, &e), 1);
  EXPECT_TRUE(e[kFront].paths[0].back_lobe);
  EXPECT_NEAR(e[kFront].paths[0].aoa_local.az_rad, degToRad(150.0), 1e-12);
  EXPECT_NEAR(e[kFront].z(0, kZAoaAz), degToRad(150.0), 1e-12);
  EXPECT_FALSE(e[kBack].paths[0].back_lobe);
  EXPECT_NEAR(e[kBack].paths[0].aoa_local.az_rad, degToRad(-30.0), 1e-12);
}

TEST(BackLobeResolver, KeepsPathsInFrontAndPathsWithoutAStrongerPartner) {
  const radio::EgoArrayLayout layout;
  std::array<ArrayChannelEstimate, radio::kNumEgoArrays> e;
  const radio::Direction aod{degToRad(-30.0), degToRad(-10.0)};
  // In front of the right array: its back-lobe image at the left array is the weaker one.
  add(&e[kRight], seenBy(kRight, degToRad(-60.0), 1e-5, 60e-9, aod));
  add(&e[kLeft], seenBy(kLeft, degToRad(-60.0), 3e-7, 60.5e-9, aod));
  // A path only the front array sees.
  add(&e[kFront], seenBy(kFront, degToRad(10.0), 1e-6, 90e-9, {0.4, -0.1}));
  // Same direction at the back array but an AoD far off: another path, not a partner.
  add(&e[kBack], seenBy(kBack, degToRad(170.0), 1e-4, 91e-9, {-0.6, -0.1}));
  const std::array<ArrayChannelEstimate, radio::kNumEgoArrays> before = e;

  EXPECT_EQ(resolveBackLobes(layout, BackLobeOptions{}, &e), 1);  // only the left image
  EXPECT_TRUE(e[kLeft].paths[0].back_lobe);
  EXPECT_NEAR(radio::wrapToPi(e[kLeft].paths[0].aoa_local.az_rad + kPi / 2.0), degToRad(-60.0),
              1e-12);
  EXPECT_FALSE(e[kRight].paths[0].back_lobe);
  EXPECT_EQ(e[kRight].paths[0].aoa_local.az_rad, before[kRight].paths[0].aoa_local.az_rad);
  EXPECT_FALSE(e[kFront].paths[0].back_lobe);
  EXPECT_EQ(e[kFront].z(0, kZAoaAz), before[kFront].z(0, kZAoaAz));
}

TEST(BackLobeResolver, APartnerLessStrongThanThePatternPredictsIsNoImage) {
  // Arrays with their own front-lobe paths (as in exports with per-array directional
  // antennas): a path at local 30 deg of the front array and a path of the back array that
  // fits the mirror geometry but is only 10 dB stronger, where the pattern predicts ~27 dB.
  const radio::EgoArrayLayout layout;
  std::array<ArrayChannelEstimate, radio::kNumEgoArrays> e;
  const radio::Direction aod{degToRad(20.0), degToRad(-8.0)};
  add(&e[kFront], seenBy(kFront, degToRad(150.0), 1e-6, 80e-9, aod));
  add(&e[kBack], seenBy(kBack, degToRad(150.0), std::pow(10.0, 0.5) * 1e-6, 75e-9, aod));
  EXPECT_EQ(resolveBackLobes(layout, BackLobeOptions{}, &e), 0);
  EXPECT_FALSE(e[kFront].paths[0].back_lobe);
}

TEST(BackLobeResolver, DisabledOrUndetectedChangesNothing) {
  const radio::EgoArrayLayout layout;
  std::array<ArrayChannelEstimate, radio::kNumEgoArrays> e;
  const radio::Direction aod{0.2, -0.1};
  add(&e[kFront], seenBy(kFront, degToRad(150.0), 1e-6, 80e-9, aod));
  add(&e[kBack], seenBy(kBack, degToRad(150.0), 1e-4, 75e-9, aod));
  BackLobeOptions off;
  off.enabled = false;
  EXPECT_EQ(resolveBackLobes(layout, off, &e), 0);
  e[kBack].paths[0].detected = false;
  EXPECT_EQ(resolveBackLobes(layout, BackLobeOptions{}, &e), 0);
  EXPECT_FALSE(e[kFront].paths[0].back_lobe);
}

TEST(BackLobeResolver, OptionsAreChecked) {
  BackLobeOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.aod_tolerance_rad = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("aod_tolerance_rad"), std::string::npos);
}

}  // namespace
}  // namespace canyon::tracker
