#pragma once

#include <complex>
#include <cstdint>
#include <string>
#include <string_view>

// Electrical properties of the scene's surfaces and their specular reflection coefficients.
//
// Source: Recommendation ITU-R P.2040-3 (08/2023), Section 2.1.4 and Table 3 ("Material
// properties"): real relative permittivity eta' = a f^b and conductivity sigma = c f^d, f in
// GHz, each row valid in a stated frequency range. The complex relative permittivity is
// eta = eta' - j sigma / (2 pi f eps0) = eta' - j 17.98 sigma / f_GHz (same section).
//
// Polarisation convention of the Fresnel coefficients (see docs/ray_tracer.md):
//   TE (perpendicular): E along s = k x n / |k x n|, normal to the plane of incidence.
//   TM (parallel):      E along p = s x k (incident) and p' = s x k' (reflected), i.e. the
//                       in-plane unit vectors; with this choice Gamma_TM = +1 for a perfect
//                       conductor and -> -1 at grazing incidence on a dielectric, so for a
//                       vertical antenna over the ground Gamma_TM is the classic two-ray
//                       "vertical" coefficient (eps sin(psi) - sqrt(eps - cos^2 psi)) / (...).
namespace canyon::channel {

/// The material classes of ITU-R P.2040-3 Table 3 this product knows.
enum class MaterialId : std::uint8_t {
  kVacuum,
  kConcrete,
  kBrick,
  kPlasterboard,
  kWood,
  kGlass,
  kMetal,
  kVeryDryGround,
  kMediumDryGround,
  kWetGround,
};
inline constexpr int kNumMaterials = 10;

/// One row of ITU-R P.2040-3 Table 3: eta' = a f^b, sigma = c f^d (f in GHz, sigma in S/m),
/// valid for f_min_ghz <= f <= f_max_ghz.
struct ItuMaterialRow {
  MaterialId id;
  const char* name;  ///< canonical name, as written in scene files
  double a, b, c, d;
  double f_min_ghz, f_max_ghz;
};

/// The Table 3 row of `id`.
const ItuMaterialRow& ituMaterialRow(MaterialId id);
/// Canonical name of `id` ("concrete", "medium_dry_ground", ...).
std::string_view materialName(MaterialId id);
/// Parses a canonical name or an alias ("ground_medium_dry", "itu_concrete", any case);
/// returns false when the name is unknown.
bool parseMaterial(std::string_view name, MaterialId* out);
/// The accepted canonical names, comma separated, for error messages.
std::string allowedMaterialNames();

/// A material's electrical properties at one frequency.
struct ElectricalProperties {
  double relative_permittivity = 1.0;  ///< eta', real part
  double conductivity_spm = 0.0;       ///< sigma, S/m
  /// eta = eta' - j sigma / (2 pi f eps0) (time dependence exp(+j w t)).
  std::complex<double> complex_permittivity{1.0, 0.0};
};

/// Evaluates Table 3 for `id` at `frequency_hz`. Outside the row's validity range it returns
/// false and says why (naming the material and its range), unless `allow_extrapolation`, in
/// which case the power laws are evaluated anyway (the ground classes are given for 1-10 GHz
/// only).
bool evaluateMaterial(MaterialId id, double frequency_hz, bool allow_extrapolation,
                      ElectricalProperties* out, std::string* why);

/// Reflection coefficients for a plane wave incident from vacuum on a half-space.
struct FresnelCoefficients {
  std::complex<double> te{-1.0, 0.0};  ///< perpendicular (s) polarisation
  std::complex<double> tm{1.0, 0.0};   ///< parallel (p) polarisation, convention above
};

/// Fresnel coefficients of a smooth, electrically thick half-space of relative permittivity
/// `eta` (the single-interface Fresnel equations) for an incidence angle theta from the normal,
/// given as
/// cos_incidence = |cos(theta)| in [0, 1]:
///   Gamma_TE = (cos t - sqrt(eta - sin^2 t)) / (cos t + sqrt(eta - sin^2 t))
///   Gamma_TM = (eta cos t - sqrt(eta - sin^2 t)) / (eta cos t + sqrt(eta - sin^2 t)).
FresnelCoefficients fresnelReflection(std::complex<double> eta, double cos_incidence);

}  // namespace canyon::channel
