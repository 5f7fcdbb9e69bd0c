#include "adapters/ns3/CanyonPathChannelModel.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <ns3/double.h>
#include <ns3/node.h>
#include <ns3/simulator.h>

namespace canyon::ns3adapter {

namespace {

constexpr double kPi = 3.14159265358979323846;
// ThreeGppSpectrumPropagationLossModel's Doppler factor uses c = 3e8 m/s (not 299792458): the
// pre-rotation must use the same to cancel it (0.3 rad apart at 15 m/s, t = 20 ms otherwise).
constexpr double kNs3SpeedOfLight_mps = 3e8;
constexpr std::size_t kMaxNs3Clusters = 255;

ns3::Vector unitVector(const WorldDirection& d) {
  const double c = std::cos(d.el_rad);
  return {c * std::cos(d.az_rad), c * std::sin(d.az_rad), std::sin(d.el_rad)};
}
double dot(const ns3::Vector& a, const ns3::Vector& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
double radToDeg(double rad) {
  return rad * 180.0 / kPi;
}

/// exp(+j 2 pi r . d_k) of every element k of `array`: ns-3's array response.
std::vector<std::complex<double>> arrayResponse(const ns3::PhasedArrayModel& array,
                                                const ns3::Vector& r) {
  std::vector<std::complex<double>> out(array.GetNumberOfElements());
  for (std::size_t k = 0; k < out.size(); ++k)
    out[k] = std::polar(1.0, 2.0 * kPi * dot(r, array.GetElementLocation(k)));
  return out;
}

uint32_t nodeOf(const ns3::Ptr<const ns3::MobilityModel>& m) {
  const ns3::Ptr<ns3::Node> node = m->GetObject<ns3::Node>();
  if (!node) throw std::invalid_argument("CanyonPathChannelModel: a mobility model has no node");
  return node->GetId();
}

}  // namespace

ns3::TypeId CanyonPathChannelModel::GetTypeId() {
  static ns3::TypeId tid =
      ns3::TypeId("canyon::CanyonPathChannelModel")
          .SetParent<ns3::MatrixBasedChannelModel>()
          .SetGroupName("Spectrum")
          .AddConstructor<CanyonPathChannelModel>()
          // ThreeGppSpectrumPropagationLossModel reads it (its Doppler factor).
          .AddAttribute("Frequency", "The carrier frequency f_c, Hz", ns3::DoubleValue(73e9),
                        ns3::MakeDoubleAccessor(&CanyonPathChannelModel::SetFrequency,
                                                &CanyonPathChannelModel::GetFrequency),
                        ns3::MakeDoubleChecker<double>(0.0));
  return tid;
}

int CanyonPathChannelModel::SetPaths(uint32_t bs_node, uint32_t car_node, ns3::Time step_time,
                                     std::vector<LinkPath> paths) {
  if (bs_node == car_node)
    throw std::invalid_argument("CanyonPathChannelModel::SetPaths: BS and car node are both " +
                                std::to_string(bs_node));
  int dropped = 0;
  if (paths.size() > kMaxNs3Clusters) {
    std::stable_sort(paths.begin(), paths.end(), [](const LinkPath& a, const LinkPath& b) {
      return std::norm(a.gain) > std::norm(b.gain);
    });
    dropped = static_cast<int>(paths.size() - kMaxNs3Clusters);
    paths.resize(kMaxNs3Clusters);
  }
  Link& link = links_[{bs_node, car_node}];
  link.generated = step_time;
  link.paths = std::move(paths);
  link.matrix = nullptr;

  // Parameters in ns-3's frame, s = BS, u = car: AOA / ZOA at the car, AOD / ZOD at the BS,
  // degrees, zenith = 90 deg - elevation; m_delay relative to the first arrival, seconds.
  auto params = ns3::Create<ChannelParams>();
  params->m_generatedTime = step_time;
  params->m_nodeIds = {bs_node, car_node};
  const std::size_t n = link.paths.size();
  double tau_min = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    tau_min = i == 0 ? link.paths[i].delay_s : std::min(tau_min, link.paths[i].delay_s);
  params->m_angle.assign(4, DoubleVector(n));
  for (std::size_t i = 0; i < n; ++i) {
    const LinkPath& p = link.paths[i];
    params->m_delay.push_back(p.delay_s - tau_min);
    params->m_angle[AOA_INDEX][i] = radToDeg(p.aoa.az_rad);
    params->m_angle[ZOA_INDEX][i] = 90.0 - radToDeg(p.aoa.el_rad);
    params->m_angle[AOD_INDEX][i] = radToDeg(p.aod.az_rad);
    params->m_angle[ZOD_INDEX][i] = 90.0 - radToDeg(p.aod.el_rad);
  }
  params->m_alpha.assign(n, 0.0);  // no scatterer Doppler (TR 37.885 6.2.3): moving cars are
  params->m_D.assign(n, 0.0);      // in the traced paths of each step already
  link.params = params;
  return dropped;
}

const CanyonPathChannelModel::Link* CanyonPathChannelModel::find(uint32_t a_node, uint32_t b_node,
                                                                 bool* a_is_bs) const {
  auto it = links_.find({a_node, b_node});
  if (it != links_.end()) {
    *a_is_bs = true;
    return &it->second;
  }
  it = links_.find({b_node, a_node});
  if (it != links_.end()) {
    *a_is_bs = false;
    return &it->second;
  }
  return nullptr;
}

ns3::Ptr<const ns3::MatrixBasedChannelModel::ChannelMatrix> CanyonPathChannelModel::GetChannel(
    ns3::Ptr<const ns3::MobilityModel> aMob, ns3::Ptr<const ns3::MobilityModel> bMob,
    ns3::Ptr<const ns3::PhasedArrayModel> aAntenna,
    ns3::Ptr<const ns3::PhasedArrayModel> bAntenna) {
  bool a_is_bs = true;
  const uint32_t a_node = nodeOf(aMob), b_node = nodeOf(bMob);
  const Link* found = find(a_node, b_node, &a_is_bs);
  if (!found)
    throw std::invalid_argument("CanyonPathChannelModel: no paths set between nodes " +
                                std::to_string(a_node) + " and " + std::to_string(b_node));
  Link& link = const_cast<Link&>(*found);
  const ns3::Ptr<const ns3::PhasedArrayModel> bs = a_is_bs ? aAntenna : bAntenna;
  const ns3::Ptr<const ns3::PhasedArrayModel> car = a_is_bs ? bAntenna : aAntenna;
  const ns3::Ptr<const ns3::MobilityModel> bs_mob = a_is_bs ? aMob : bMob;
  const ns3::Ptr<const ns3::MobilityModel> car_mob = a_is_bs ? bMob : aMob;
  const std::pair<uint32_t, uint32_t> antennas{bs->GetId(), car->GetId()};
  // One matrix per step and array pair: ns-3 asks again for every transmission.
  if (link.matrix && link.matrix_antennas == antennas) return link.matrix;

  auto m = ns3::Create<ChannelMatrix>();
  m->m_generatedTime = link.generated;
  m->m_antennaPair = antennas;  // (s, u) = (BS, car)
  m->m_nodeIds = {a_is_bs ? a_node : b_node, a_is_bs ? b_node : a_node};
  const std::size_t ns = bs->GetNumberOfElements(), nu = car->GetNumberOfElements();
  const std::size_t np = link.paths.size();
  m->m_channel.assign(nu, Complex2DVector(ns, ns3::PhasedArrayModel::ComplexVector(np)));
  const ns3::Vector v_bs = bs_mob->GetVelocity(), v_car = car_mob->GetVelocity();
  const double t_s = link.generated.GetSeconds();
  for (std::size_t n = 0; n < np; ++n) {
    const LinkPath& p = link.paths[n];
    const ns3::Vector r_bs = unitVector(p.aod), r_car = unitVector(p.aoa);
    // Strip the carrier phase (ns-3 applies exp(-j 2 pi f tau'_n)); undo ns-3's Doppler phase at
    // the step time (zero with zero velocities).
    const double doppler_rad = 2.0 * kPi * t_s * frequency_hz_ / kNs3SpeedOfLight_mps *
                               (dot(r_car, v_car) + dot(r_bs, v_bs));
    const std::complex<double> g =
        p.gain * std::polar(1.0, 2.0 * kPi * frequency_hz_ * p.delay_s - doppler_rad);
    const std::vector<std::complex<double>> a = arrayResponse(*car, r_car);
    const std::vector<std::complex<double>> b = arrayResponse(*bs, r_bs);
    for (std::size_t u = 0; u < nu; ++u) {
      const std::complex<double> ga = g * a[u];
      for (std::size_t s = 0; s < ns; ++s) m->m_channel[u][s][n] = ga * b[s];
    }
  }
  link.matrix = m;
  link.matrix_antennas = antennas;
  ++matrices_built_;
  return m;
}

ns3::Ptr<const ns3::MatrixBasedChannelModel::ChannelParams> CanyonPathChannelModel::GetParams(
    ns3::Ptr<const ns3::MobilityModel> aMob, ns3::Ptr<const ns3::MobilityModel> bMob) const {
  bool a_is_bs = true;
  const Link* link = find(nodeOf(aMob), nodeOf(bMob), &a_is_bs);
  if (!link)
    throw std::invalid_argument("CanyonPathChannelModel: no paths set between nodes " +
                                std::to_string(nodeOf(aMob)) + " and " +
                                std::to_string(nodeOf(bMob)));
  return link->params;
}

}  // namespace canyon::ns3adapter
