#include "adapters/ns3/CanyonArrays.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <ns3/double.h>
#include <ns3/isotropic-antenna-model.h>
#include <ns3/pointer.h>
#include <ns3/uinteger.h>

namespace canyon::ns3adapter {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// The UPA's angle attributes accept [-pi, pi].
double wrapToPi(double rad) {
  return std::remainder(rad, 2.0 * kPi);
}

ns3::Ptr<ns3::UniformPlanarArray> makeUpa(int columns, int rows, const char* who) {
  if (columns < 1 || rows < 1)
    throw std::invalid_argument(std::string(who) + ": columns " + std::to_string(columns) +
                                ", rows " + std::to_string(rows) + ": allowed >= 1");
  auto upa = ns3::CreateObject<ns3::UniformPlanarArray>();
  upa->SetAttribute("NumColumns", ns3::UintegerValue(static_cast<uint32_t>(columns)));
  upa->SetAttribute("NumRows", ns3::UintegerValue(static_cast<uint32_t>(rows)));
  upa->SetAttribute("AntennaHorizontalSpacing", ns3::DoubleValue(0.5));
  upa->SetAttribute("AntennaVerticalSpacing", ns3::DoubleValue(0.5));
  upa->SetAttribute("AntennaElement",
                    ns3::PointerValue(ns3::CreateObject<ns3::IsotropicAntennaModel>()));
  return upa;
}

}  // namespace

ns3::Ptr<ns3::UniformPlanarArray> MakeBsArray(int columns, int rows, double boresight_az_rad) {
  auto upa = makeUpa(columns, rows, "MakeBsArray");
  upa->SetAttribute("BearingAngle", ns3::DoubleValue(wrapToPi(boresight_az_rad)));
  upa->SetAttribute("DowntiltAngle", ns3::DoubleValue(0.0));
  return upa;
}

ns3::Ptr<ns3::UniformPlanarArray> MakeCarArray(int columns, int rows, double boresight_az_rad) {
  auto upa = makeUpa(columns, rows, "MakeCarArray");
  OrientCarArray(*upa, boresight_az_rad);
  return upa;
}

void OrientCarArray(ns3::UniformPlanarArray& array, double boresight_az_rad) {
  array.SetAttribute("BearingAngle", ns3::DoubleValue(wrapToPi(boresight_az_rad + kPi)));
  array.SetAttribute("DowntiltAngle", ns3::DoubleValue(kPi));
}

ns3::PhasedArrayModel::ComplexVector BeamWeights(const ns3::PhasedArrayModel& array,
                                                 const WorldDirection& direction) {
  const double c = std::cos(direction.el_rad);
  const ns3::Vector r(c * std::cos(direction.az_rad), c * std::sin(direction.az_rad),
                      std::sin(direction.el_rad));
  const std::size_t n = array.GetNumberOfElements();
  const double norm = 1.0 / std::sqrt(static_cast<double>(n));
  ns3::PhasedArrayModel::ComplexVector w(n);
  for (std::size_t k = 0; k < n; ++k) {
    const ns3::Vector d = array.GetElementLocation(k);
    w[k] = std::polar(norm, -2.0 * kPi * (r.x * d.x + r.y * d.y + r.z * d.z));
  }
  return w;
}

}  // namespace canyon::ns3adapter
