#include "channel/raytrace/Material.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cctype>
#include <cmath>
#include <sstream>

namespace canyon::channel {
namespace {

// ITU-R P.2040-3 Table 3 (a, b, c, d; frequency range in GHz). Only the rows this product
// uses; glass and ceiling board have a second row for 220-450 GHz that is not needed here.
// Metal: sigma = 1e7 S/m, effectively a perfect conductor at mmWave (|Gamma| = 1 - 1e-3).
constexpr std::array<ItuMaterialRow, kNumMaterials> kTable3{{
    {MaterialId::kVacuum, "vacuum", 1.0, 0.0, 0.0, 0.0, 0.001, 100.0},
    {MaterialId::kConcrete, "concrete", 5.24, 0.0, 0.0462, 0.7822, 1.0, 100.0},
    {MaterialId::kBrick, "brick", 3.91, 0.0, 0.0238, 0.16, 1.0, 40.0},
    {MaterialId::kPlasterboard, "plasterboard", 2.73, 0.0, 0.0085, 0.9395, 1.0, 100.0},
    {MaterialId::kWood, "wood", 1.99, 0.0, 0.0047, 1.0718, 0.001, 100.0},
    {MaterialId::kGlass, "glass", 6.31, 0.0, 0.0036, 1.3394, 0.1, 100.0},
    {MaterialId::kMetal, "metal", 1.0, 0.0, 1.0e7, 0.0, 1.0, 100.0},
    {MaterialId::kVeryDryGround, "very_dry_ground", 3.0, 0.0, 0.00015, 2.52, 1.0, 10.0},
    {MaterialId::kMediumDryGround, "medium_dry_ground", 15.0, -0.1, 0.035, 1.63, 1.0, 10.0},
    {MaterialId::kWetGround, "wet_ground", 30.0, -0.4, 0.15, 1.30, 1.0, 10.0},
}};

struct Alias {
  const char* name;
  MaterialId id;
};
// Alternative spellings seen in scene files (e.g. the canyon's comment says ground_medium_dry).
constexpr std::array<Alias, 4> kAliases{{
    {"air", MaterialId::kVacuum},
    {"ground_very_dry", MaterialId::kVeryDryGround},
    {"ground_medium_dry", MaterialId::kMediumDryGround},
    {"ground_wet", MaterialId::kWetGround},
}};

std::string lowerCase(std::string_view s) {
  std::string out(s);
  for (char& ch : out) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return out;
}

}  // namespace

const ItuMaterialRow& ituMaterialRow(MaterialId id) {
  const auto index = static_cast<std::size_t>(id);
  assert(index < kTable3.size() && kTable3[index].id == id);
  return kTable3[index];
}

std::string_view materialName(MaterialId id) {
  return ituMaterialRow(id).name;
}

bool parseMaterial(std::string_view name, MaterialId* out) {
  std::string key = lowerCase(name);
  // Sionna/Mitsuba style prefixes.
  for (std::string_view prefix : {std::string_view("mat-itu_"), std::string_view("itu_")}) {
    if (key.rfind(prefix, 0) == 0) key.erase(0, prefix.size());
  }
  for (const ItuMaterialRow& row : kTable3) {
    if (key == row.name) {
      *out = row.id;
      return true;
    }
  }
  for (const Alias& alias : kAliases) {
    if (key == alias.name) {
      *out = alias.id;
      return true;
    }
  }
  return false;
}

std::string allowedMaterialNames() {
  std::string out;
  for (const ItuMaterialRow& row : kTable3) {
    if (!out.empty()) out += ", ";
    out += row.name;
  }
  return out;
}

bool evaluateMaterial(MaterialId id, double frequency_hz, bool allow_extrapolation,
                      ElectricalProperties* out, std::string* why) {
  assert(out != nullptr);
  const ItuMaterialRow& row = ituMaterialRow(id);
  const double f_ghz = frequency_hz * 1e-9;
  if (!(f_ghz > 0.0) || !std::isfinite(f_ghz)) {
    if (why) *why = "frequency must be positive and finite";
    return false;
  }
  if (!allow_extrapolation && (f_ghz < row.f_min_ghz || f_ghz > row.f_max_ghz)) {
    if (why) {
      std::ostringstream msg;
      msg << "material '" << row.name << "' is given by ITU-R P.2040-3 Table 3 for "
          << row.f_min_ghz << " to " << row.f_max_ghz << " GHz only, not " << f_ghz
          << " GHz (choose another material or allow extrapolation)";
      *why = msg.str();
    }
    return false;
  }
  out->relative_permittivity = row.a * std::pow(f_ghz, row.b);
  out->conductivity_spm = row.c * std::pow(f_ghz, row.d);
  // eta'' = sigma / (2 pi f eps0) = 17.98 sigma / f_GHz (P.2040-3 Section 2.1.4).
  const double eta_imag = 17.98 * out->conductivity_spm / f_ghz;
  out->complex_permittivity = std::complex<double>(out->relative_permittivity, -eta_imag);
  return true;
}

FresnelCoefficients fresnelReflection(std::complex<double> eta, double cos_incidence) {
  assert(cos_incidence >= -1e-12 && cos_incidence <= 1.0 + 1e-12);
  const double c = std::clamp(cos_incidence, 0.0, 1.0);
  const double sin2 = 1.0 - c * c;
  // Principal branch: Re >= 0, so the transmitted wave decays into the material.
  const std::complex<double> root = std::sqrt(eta - sin2);
  FresnelCoefficients out;
  out.te = (c - root) / (c + root);
  out.tm = (eta * c - root) / (eta * c + root);
  return out;
}

}  // namespace canyon::channel
