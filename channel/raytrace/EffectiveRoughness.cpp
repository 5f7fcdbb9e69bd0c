#include "channel/raytrace/EffectiveRoughness.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "channel/radio/Constants.h"

namespace canyon::channel {

bool ScatteringParameters::IsValid(std::string* why, const std::string& prefix) const {
  auto bad = [&](const std::string& message) {
    if (why) *why = prefix + message;
    return false;
  };
  if (!(s >= 0.0 && s <= 1.0)) {
    std::ostringstream m;
    m << "scattering_s = " << s << " is out of range [0, 1]";
    return bad(m.str());
  }
  if (alpha_r < 0 || alpha_r > kMaxLobeExponent)
    return bad("scattering_alpha_r = " + std::to_string(alpha_r) + " is out of range [0, " +
               std::to_string(kMaxLobeExponent) + "]");
  if (!(lambda >= 0.0 && lambda <= 1.0)) {
    std::ostringstream m;
    m << "scattering_lambda = " << lambda << " is out of range [0, 1]";
    return bad(m.str());
  }
  if (alpha_i < 0 || alpha_i > kMaxLobeExponent)
    return bad("scattering_alpha_i = " + std::to_string(alpha_i) + " is out of range [0, " +
               std::to_string(kMaxLobeExponent) + "]");
  return true;
}

ScatteringParameters defaultScattering(MaterialId material) {
  // S and alpha_R per class (docs/ray_tracer.md, table "Diffuse scattering defaults").
  ScatteringParameters p;
  switch (material) {
    case MaterialId::kVacuum:
      p.s = 0.0;
      break;
    case MaterialId::kConcrete:
    case MaterialId::kBrick:
      p.s = 0.4;
      p.alpha_r = 4;
      break;
    case MaterialId::kPlasterboard:
    case MaterialId::kWood:
      p.s = 0.3;
      p.alpha_r = 4;
      break;
    case MaterialId::kGlass:  // glass facades: frames and mullions (fit on ds1, ray_tracer.md)
      p.s = 0.3;
      p.alpha_r = 4;
      break;
    case MaterialId::kMetal:
      p.s = 0.2;
      p.alpha_r = 4;
      break;
    case MaterialId::kVeryDryGround:
    case MaterialId::kMediumDryGround:
    case MaterialId::kWetGround:
      p.s = 0.3;
      p.alpha_r = 4;
      break;
  }
  return p;
}

double erLobeIntegral(int alpha, double cos_theta_i) {
  const double c = std::clamp(cos_theta_i, 0.0, 1.0);
  const double sin2 = 1.0 - c * c;
  double sum = 0.0;
  double binom = 1.0;  // C(alpha, j)
  for (int j = 0; j <= alpha; ++j) {
    double i_j = 2.0 * kPi / (j + 1);
    if (j % 2 == 1) {
      // cos(theta) sum_{w=0}^{(j-1)/2} C(2w, w) (sin^2 theta / 4)^w
      double inner = 0.0, term = 1.0;  // term = C(2w, w) (sin^2 / 4)^w
      for (int w = 0; w <= (j - 1) / 2; ++w) {
        inner += term;
        term *= (2.0 * w + 1.0) * (2.0 * w + 2.0) / ((w + 1.0) * (w + 1.0)) * 0.25 * sin2;
      }
      i_j *= c * inner;
    }
    sum += binom * i_j;
    binom = binom * (alpha - j) / (j + 1);
  }
  return sum / std::pow(2.0, alpha);
}

double erScatteredIntensity(const ScatteringParameters& p, double cos_theta_i, double cos_psi_r,
                            double cos_psi_i) {
  const double c = std::clamp(cos_theta_i, 0.0, 1.0);
  double shape = p.lambda * erLobe(p.alpha_r, cos_psi_r);
  double norm = p.lambda * erLobeIntegral(p.alpha_r, c);
  if (p.lambda < 1.0) {
    shape += (1.0 - p.lambda) * erLobe(p.alpha_i, cos_psi_i);
    norm += (1.0 - p.lambda) * erLobeIntegral(p.alpha_i, c);
  }
  return norm > 0.0 ? p.s * p.s * c * shape / norm : 0.0;
}

double erSpecularFactor(const ScatteringParameters& p) {
  return std::sqrt(std::max(0.0, 1.0 - p.s * p.s));
}

}  // namespace canyon::channel
