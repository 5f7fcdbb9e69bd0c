#pragma once

#include <string>

#include "channel/raytrace/Material.h"

// Degli-Esposti's effective-roughness (ER) model of diffuse scattering from a rough wall
// element of area dA (V. Degli-Esposti, F. Fuschini, E. M. Vitucci, G. Falciasecca,
// "Measurement and modelling of scattering from buildings", IEEE Trans. Antennas Propag. 55(1),
// 2007, eqs. 2-8): the scattered power is the fraction S^2 of the power incident on the element,
// spread over the half-space in front of it by a lobe centred on the specular direction
// (exponent alpha_R), optionally plus a backscatter lobe centred on the direction back to the
// source (exponent alpha_i, share 1 - Lambda). The specular reflection of a rough face keeps the
// rest: its coefficient is R = sqrt(1 - S^2) times the Fresnel coefficient, so the energy
// balances.
namespace canyon::channel {

inline constexpr int kMaxLobeExponent = 20;

/// ER parameters of one surface class.
struct ScatteringParameters {
  /// Scattering coefficient S, [0, 1]: |E_scattered|^2 / |E_incident|^2 integrated over the
  /// element (0: smooth, specular only).
  double s = 0.4;
  /// Exponent of the forward lobe ((1 + cos psi_R) / 2)^alpha_R about the specular direction,
  /// 0 (uniform over the half-space) .. kMaxLobeExponent.
  int alpha_r = 4;
  /// Share Lambda of the forward lobe, [0, 1]; 1 - Lambda goes to the backscatter lobe
  /// ((1 + cos psi_i) / 2)^alpha_i about the direction back to the source. 1 = no backscatter.
  double lambda = 1.0;
  /// Exponent of the backscatter lobe, 0 .. kMaxLobeExponent.
  int alpha_i = 4;

  /// Whether every field is in range; otherwise names the field and its range in `why`
  /// (prefixed by `prefix`).
  bool IsValid(std::string* why, const std::string& prefix = "") const;
};

/// The documented defaults per material (docs/ray_tracer.md, "Diffuse scattering").
ScatteringParameters defaultScattering(MaterialId material);

/// ((1 + cos_psi) / 2)^alpha, the ER lobe shape (inline: the tracer's inner loop).
inline double erLobe(int alpha, double cos_psi) {
  const double c = cos_psi < -1.0 ? -1.0 : (cos_psi > 1.0 ? 1.0 : cos_psi);
  const double base = 0.5 * (1.0 + c);
  double out = 1.0;
  for (int i = 0; i < alpha; ++i) out *= base;
  return out;
}

/// F(alpha, theta_i) = integral over the front half-space of ((1 + cos psi) / 2)^alpha d Omega,
/// psi the angle from a lobe axis at theta_i from the normal. Closed form of Degli-Esposti et
/// al. (2007, eq. 8): F = 2^-alpha sum_j C(alpha, j) I_j with I_j = 2 pi / (j + 1) for even j
/// and I_j = 2 pi / (j + 1) cos(theta_i) sum_{w=0}^{(j-1)/2} C(2w, w) sin^(2w)(theta_i) / 4^w
/// for odd j. F(0, .) = 2 pi.
double erLobeIntegral(int alpha, double cos_theta_i);

/// Scattered intensity of a unit-area element per unit incident power density, per steradian:
///   I = S^2 cos(theta_i) [Lambda f_R(psi_R) + (1 - Lambda) f_i(psi_i)]
///       / [Lambda F(alpha_R) + (1 - Lambda) F(alpha_i)],
/// so that the integral of I over the front half-space is S^2 cos(theta_i): the element scatters
/// S^2 times the power it intercepts. cos_psi_r: scattering direction . specular direction;
/// cos_psi_i: scattering direction . direction back to the source.
double erScatteredIntensity(const ScatteringParameters& p, double cos_theta_i, double cos_psi_r,
                            double cos_psi_i);

/// The specular reflection coefficient's factor on a rough face: sqrt(1 - S^2).
double erSpecularFactor(const ScatteringParameters& p);

}  // namespace canyon::channel
