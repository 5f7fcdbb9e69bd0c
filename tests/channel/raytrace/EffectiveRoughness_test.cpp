// The effective-roughness model against closed forms: the lobe integral (uniform lobe: 2 pi;
// any lobe: numerical quadrature over the half-space), the energy balance (scattered power =
// S^2 times the intercepted power), the specular factor sqrt(1 - S^2), parameter validation.
#include "channel/raytrace/EffectiveRoughness.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "channel/radio/Constants.h"

namespace canyon::channel {
namespace {

// Midpoint quadrature over the half-space z > 0 of f(u) d Omega.
template <class F>
double integrateHalfSpace(F f, int n_theta = 600, int n_phi = 1200) {
  const double dt = 0.5 * kPi / n_theta, dp = 2.0 * kPi / n_phi;
  double sum = 0.0;
  for (int i = 0; i < n_theta; ++i) {
    const double t = (i + 0.5) * dt;
    for (int j = 0; j < n_phi; ++j) {
      const double p = (j + 0.5) * dp;
      const double ux = std::sin(t) * std::cos(p), uy = std::sin(t) * std::sin(p), uz = std::cos(t);
      sum += f(ux, uy, uz) * std::sin(t) * dt * dp;
    }
  }
  return sum;
}

TEST(EffectiveRoughness, UniformLobeIntegratesToTwoPi) {
  for (double c : {1.0, 0.7, 0.2, 0.0}) EXPECT_DOUBLE_EQ(erLobeIntegral(0, c), 2.0 * kPi);
  // alpha = 1: (1 + cos psi) / 2 integrates to pi + (pi / 2) cos(theta_i) (I_1 = pi cos).
  for (double c : {1.0, 0.5, 0.1}) EXPECT_NEAR(erLobeIntegral(1, c), kPi + 0.5 * kPi * c, 1e-12);
}

TEST(EffectiveRoughness, LobeIntegralMatchesQuadrature) {
  for (int alpha : {2, 3, 4, 7, 12}) {
    for (double theta_deg : {0.0, 30.0, 60.0, 85.0}) {
      const double t = degToRad(theta_deg);
      // Specular direction at theta_i from the normal z.
      const double ax = std::sin(t), az = std::cos(t);
      const double numeric = integrateHalfSpace(
          [&](double x, double, double z) { return erLobe(alpha, ax * x + az * z); });
      EXPECT_NEAR(erLobeIntegral(alpha, std::cos(t)), numeric, 2e-5 * numeric)
          << "alpha " << alpha << " theta " << theta_deg;
    }
  }
}

TEST(EffectiveRoughness, ScatteredPowerIsSSquaredTimesIntercepted) {
  ScatteringParameters p;
  p.s = 0.45;
  for (double lambda : {1.0, 0.6}) {
    p.lambda = lambda;
    p.alpha_r = 4;
    p.alpha_i = 3;
    for (double theta_deg : {10.0, 45.0, 75.0}) {
      const double t = degToRad(theta_deg);
      // Incident along (sin t, 0, -cos t): specular (sin t, 0, cos t), back (-sin t, 0, cos t).
      const double total = integrateHalfSpace([&](double x, double, double z) {
        return erScatteredIntensity(p, std::cos(t), std::sin(t) * x + std::cos(t) * z,
                                    -std::sin(t) * x + std::cos(t) * z);
      });
      EXPECT_NEAR(total, p.s * p.s * std::cos(t), 1e-5 * total)
          << "lambda " << lambda << " theta " << theta_deg;
    }
  }
}

TEST(EffectiveRoughness, SpecularFactorBalancesTheEnergy) {
  ScatteringParameters p;
  for (double s : {0.0, 0.2, 0.4, 1.0}) {
    p.s = s;
    EXPECT_DOUBLE_EQ(erSpecularFactor(p), std::sqrt(1.0 - s * s));
    EXPECT_NEAR(erSpecularFactor(p) * erSpecularFactor(p) + s * s, 1.0, 1e-15);
  }
}

TEST(EffectiveRoughness, ValidationNamesTheField) {
  ScatteringParameters p;
  std::string why;
  EXPECT_TRUE(p.IsValid(&why)) << why;
  p.s = 1.5;
  EXPECT_FALSE(p.IsValid(&why, "ground_scattering."));
  EXPECT_NE(why.find("ground_scattering.scattering_s = 1.5"), std::string::npos) << why;
  EXPECT_NE(why.find("[0, 1]"), std::string::npos) << why;
  p = {};
  p.alpha_r = 21;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_NE(why.find("scattering_alpha_r = 21"), std::string::npos) << why;
  p = {};
  p.lambda = -0.1;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_NE(why.find("scattering_lambda"), std::string::npos) << why;
  p = {};
  p.alpha_i = -1;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_NE(why.find("scattering_alpha_i"), std::string::npos) << why;
  for (int m = 0; m < kNumMaterials; ++m)
    EXPECT_TRUE(defaultScattering(static_cast<MaterialId>(m)).IsValid(&why)) << why;
}

}  // namespace
}  // namespace canyon::channel
