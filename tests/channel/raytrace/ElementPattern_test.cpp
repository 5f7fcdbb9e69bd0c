// 3GPP TR 38.901 Table 7.3-1 element pattern.
#include "channel/raytrace/ElementPattern.h"

#include <cmath>

#include <gtest/gtest.h>

#include "channel/radio/Constants.h"

namespace canyon::channel {
namespace {

TEST(ElementPattern, BoresightBeamwidthAndFrontBack) {
  const ElementPattern p = ElementPattern::k3gpp38901;
  const double bore = degToRad(30.0);
  EXPECT_DOUBLE_EQ(elementGainDbi(p, bore, 0.0, bore), 8.0);
  // 3 dB down at half the 65 deg beamwidth, in azimuth and in elevation.
  EXPECT_NEAR(elementGainDbi(p, bore + degToRad(32.5), 0.0, bore), 5.0, 1e-12);
  EXPECT_NEAR(elementGainDbi(p, bore, degToRad(-32.5), bore), 5.0, 1e-12);
  // Behind: the 30 dB front-back ratio, also across the +-180 deg wrap.
  EXPECT_NEAR(elementGainDbi(p, bore + kPi, 0.0, bore), 8.0 - 30.0, 1e-12);
  EXPECT_NEAR(elementGainDbi(p, bore - kPi + 1e-9, 0.0, bore), 8.0 - 30.0, 1e-6);
  // Combined attenuation is capped at 30 dB.
  EXPECT_NEAR(elementGainDbi(p, bore + kPi, degToRad(80.0), bore), 8.0 - 30.0, 1e-12);
  // Sideways: 12 (90/65)^2 dB.
  EXPECT_NEAR(elementGainDbi(p, bore + kPi / 2, 0.0, bore), 8.0 - 12.0 * std::pow(90.0 / 65.0, 2),
              1e-12);
  EXPECT_NEAR(elementPowerGain(p, bore, 0.0, bore), std::pow(10.0, 0.8), 1e-12);
}

// On the body: the 3GPP element in front (to and including 90 deg), nothing behind.
TEST(ElementPattern, OnBodyIsTheElementInFrontAndDarkBehind) {
  const ElementPattern on = ElementPattern::k3gpp38901OnBody;
  const ElementPattern free = ElementPattern::k3gpp38901;
  const double bore = degToRad(-90.0);
  for (double off_deg : {0.0, 20.0, -45.0, 89.0, 90.0, -90.0})
    for (double el_deg : {0.0, 10.0, -30.0})
      EXPECT_EQ(elementGainDbi(on, bore + degToRad(off_deg), degToRad(el_deg), bore),
                elementGainDbi(free, bore + degToRad(off_deg), degToRad(el_deg), bore))
          << off_deg << " " << el_deg;
  for (double off_deg : {90.5, -91.0, 135.0, 180.0, -179.0}) {
    EXPECT_EQ(elementPowerGain(on, bore + degToRad(off_deg), degToRad(10.0), bore), 0.0) << off_deg;
    EXPECT_TRUE(std::isinf(elementGainDbi(on, bore + degToRad(off_deg), 0.0, bore)));
  }
  ElementPattern out = ElementPattern::kIsotropic;
  EXPECT_TRUE(parseElementPattern("3gpp38901_on_body", &out));
  EXPECT_EQ(out, on);
  EXPECT_STREQ(elementPatternName(on), "3gpp38901_on_body");
}

TEST(ElementPattern, Isotropic) {
  EXPECT_EQ(elementGainDbi(ElementPattern::kIsotropic, 1.0, 0.5, -2.0), 0.0);
  EXPECT_EQ(elementPowerGain(ElementPattern::kIsotropic, 1.0, 0.5, -2.0), 1.0);
  ElementPattern out = ElementPattern::kIsotropic;
  EXPECT_TRUE(parseElementPattern("3gpp38901", &out));
  EXPECT_EQ(out, ElementPattern::k3gpp38901);
  EXPECT_FALSE(parseElementPattern("dipole", &out));
}

}  // namespace
}  // namespace canyon::channel
