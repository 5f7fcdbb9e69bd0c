// Materials: ITU-R P.2040-3 Table 3 at 73 GHz, the validity ranges, and the Fresnel
// coefficients against closed forms and limits.
#include "channel/raytrace/Material.h"

#include <cmath>
#include <complex>
#include <string>

#include <gtest/gtest.h>

#include "channel/radio/Constants.h"

namespace canyon::channel {
namespace {

TEST(Material, Table3ValuesAt73GHz) {
  ElectricalProperties p;
  std::string why;
  ASSERT_TRUE(evaluateMaterial(MaterialId::kConcrete, 73e9, false, &p, &why)) << why;
  // eta' = 5.24, sigma = 0.0462 * 73^0.7822 S/m, eta'' = 17.98 sigma / 73.
  const double sigma = 0.0462 * std::pow(73.0, 0.7822);
  EXPECT_DOUBLE_EQ(p.relative_permittivity, 5.24);
  EXPECT_NEAR(p.conductivity_spm, sigma, 1e-12);
  EXPECT_NEAR(p.conductivity_spm, 1.3254, 1e-3);
  EXPECT_NEAR(p.complex_permittivity.imag(), -17.98 * sigma / 73.0, 1e-12);

  ASSERT_TRUE(evaluateMaterial(MaterialId::kGlass, 73e9, false, &p, &why)) << why;
  EXPECT_DOUBLE_EQ(p.relative_permittivity, 6.31);
  EXPECT_NEAR(p.conductivity_spm, 0.0036 * std::pow(73.0, 1.3394), 1e-12);

  ASSERT_TRUE(evaluateMaterial(MaterialId::kMetal, 73e9, false, &p, &why)) << why;
  EXPECT_DOUBLE_EQ(p.conductivity_spm, 1e7);
  // 17.98 is 1 / (2 pi eps0 1e9): check the constant itself.
  const double eps0 = 8.8541878128e-12;
  EXPECT_NEAR(17.98, 1.0 / (2.0 * kPi * eps0 * 1e9), 0.01);
}

TEST(Material, OutsideValidityIsAnErrorNamingTheRange) {
  ElectricalProperties p;
  std::string why;
  EXPECT_FALSE(evaluateMaterial(MaterialId::kMediumDryGround, 73e9, false, &p, &why));
  EXPECT_NE(why.find("medium_dry_ground"), std::string::npos) << why;
  EXPECT_NE(why.find("10 GHz"), std::string::npos) << why;
  EXPECT_FALSE(evaluateMaterial(MaterialId::kBrick, 73e9, false, &p, &why));  // 1-40 GHz
  EXPECT_FALSE(evaluateMaterial(MaterialId::kConcrete, 120e9, false, &p, &why));
  // Extrapolation on request: eta' = 15 f^-0.1, sigma = 0.035 f^1.63.
  ASSERT_TRUE(evaluateMaterial(MaterialId::kMediumDryGround, 73e9, true, &p, &why));
  EXPECT_NEAR(p.relative_permittivity, 15.0 * std::pow(73.0, -0.1), 1e-12);
  EXPECT_NEAR(p.conductivity_spm, 0.035 * std::pow(73.0, 1.63), 1e-9);
  EXPECT_TRUE(evaluateMaterial(MaterialId::kMediumDryGround, 5e9, false, &p, &why));
}

TEST(Material, ParsesNamesAndAliases) {
  MaterialId id = MaterialId::kVacuum;
  EXPECT_TRUE(parseMaterial("concrete", &id));
  EXPECT_EQ(id, MaterialId::kConcrete);
  EXPECT_TRUE(parseMaterial("Glass", &id));
  EXPECT_EQ(id, MaterialId::kGlass);
  EXPECT_TRUE(parseMaterial("ground_medium_dry", &id));
  EXPECT_EQ(id, MaterialId::kMediumDryGround);
  EXPECT_TRUE(parseMaterial("itu_wet_ground", &id));
  EXPECT_EQ(id, MaterialId::kWetGround);
  EXPECT_FALSE(parseMaterial("unobtainium", &id));
  const std::string allowed = allowedMaterialNames();
  for (const char* name : {"concrete", "glass", "metal", "medium_dry_ground", "brick", "wood",
                           "plasterboard", "very_dry_ground", "wet_ground"})
    EXPECT_NE(allowed.find(name), std::string::npos) << name;
}

TEST(Fresnel, NormalIncidenceAndGrazing) {
  const std::complex<double> eta(5.24, -0.33);
  const FresnelCoefficients n = fresnelReflection(eta, 1.0);
  const std::complex<double> root = std::sqrt(eta);
  EXPECT_NEAR(std::abs(n.te - (1.0 - root) / (1.0 + root)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(n.tm + n.te), 0.0, 1e-12);  // TM = -TE at normal incidence
  const FresnelCoefficients g = fresnelReflection(eta, 0.0);
  EXPECT_NEAR(std::abs(g.te + 1.0), 0.0, 1e-12);  // both -> -1 at grazing incidence
  EXPECT_NEAR(std::abs(g.tm + 1.0), 0.0, 1e-12);
}

TEST(Fresnel, BrewsterAngleOfALosslessDielectric) {
  const double eps = 4.0;
  const double theta_b = std::atan(std::sqrt(eps));
  const FresnelCoefficients b = fresnelReflection(eps, std::cos(theta_b));
  EXPECT_NEAR(std::abs(b.tm), 0.0, 1e-12);
  EXPECT_GT(std::abs(b.te), 0.5);
}

TEST(Fresnel, MatchesTheClosedFormAtAnyAngle) {
  const std::complex<double> eta(6.31, -17.98 * 0.0036 * std::pow(73.0, 1.3394) / 73.0);
  for (double deg = 0.0; deg < 90.0; deg += 7.5) {
    const double t = deg * kPi / 180.0;
    const std::complex<double> root = std::sqrt(eta - std::sin(t) * std::sin(t));
    const std::complex<double> te = (std::cos(t) - root) / (std::cos(t) + root);
    const std::complex<double> tm = (eta * std::cos(t) - root) / (eta * std::cos(t) + root);
    const FresnelCoefficients f = fresnelReflection(eta, std::cos(t));
    EXPECT_NEAR(std::abs(f.te - te), 0.0, 1e-12) << deg;
    EXPECT_NEAR(std::abs(f.tm - tm), 0.0, 1e-12) << deg;
    EXPECT_LE(std::abs(f.te), 1.0);
    EXPECT_LE(std::abs(f.tm), 1.0);
  }
}

TEST(Fresnel, MetalIsNearlyAPerfectConductor) {
  ElectricalProperties p;
  ASSERT_TRUE(evaluateMaterial(MaterialId::kMetal, 73e9, false, &p, nullptr));
  // |eta| = 2.5e6: Gamma_TE = -1 and Gamma_TM = +1 (this convention) up to about
  // 2 / (cos sqrt|eta|), i.e. 1e-3 at normal incidence and 1.3 % at cos = 0.1.
  const double root = std::sqrt(std::abs(p.complex_permittivity));
  for (double c : {1.0, 0.7, 0.3, 0.1}) {
    const FresnelCoefficients f = fresnelReflection(p.complex_permittivity, c);
    EXPECT_NEAR(std::abs(f.te + 1.0), 0.0, 2.0 * c / root) << c;
    EXPECT_NEAR(std::abs(f.tm - 1.0), 0.0, 2.0 / (c * root)) << c;
  }
}

}  // namespace
}  // namespace canyon::channel
