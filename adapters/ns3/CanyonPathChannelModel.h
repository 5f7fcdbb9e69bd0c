#pragma once

#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include <ns3/matrix-based-channel-model.h>
#include <ns3/mobility-model.h>
#include <ns3/nstime.h>
#include <ns3/phased-array-model.h>

#include "adapters/ns3/LinkTypes.h"

// canyon-cosim's per-path MIMO channel as an ns-3 MatrixBasedChannelModel (docs/ns3.md), for
// ns3::ThreeGppSpectrumPropagationLossModel. Per (BS node, car-array node) it holds the current
// step's paths and builds, with the element locations d (in wavelengths) of the two
// PhasedArrayModels and ns-3's own phase convention (ThreeGppChannelModel's, 3GPP TR 38.901
// eq. 7.5-22: an element at d sees a plane wave of direction r-hat with exp(+j 2 pi r-hat . d)),
//   H[u][s][n] = g_n exp(+j 2 pi f_c tau_n) a_u(n) b_s(n),
//   a_u(n) = exp(+j 2 pi r-hat_car,n . d_u),  b_s(n) = exp(+j 2 pi r-hat_bs,n . d_s),
// s = BS (the transmitter of the stored orientation), u = car array. The carrier phase is taken
// out of g_n because the spectrum model applies exp(-j 2 pi f tau'_n) per sub-band itself, with
// tau'_n = m_delay[n] = tau_n - tau_min (seconds). The element patterns are in g_n (the ray
// tracer's), so the arrays' own patterns are never evaluated here: give them isotropic elements.
// Doppler: with zero velocities (the default) ns-3 adds none and H is constant over a step
// (block fading). With velocities, each path is pre-rotated by exp(-j 2 pi f_c t_k v . r-hat / c)
// so that ns-3's Doppler phase, computed from the absolute time, is zero at the step time t_k and
// only the motion within the step adds phase.
namespace canyon::ns3adapter {

class CanyonPathChannelModel : public ns3::MatrixBasedChannelModel {
 public:
  static ns3::TypeId GetTypeId();
  CanyonPathChannelModel() = default;

  /// The step's paths between the BS node and a car-array node (ns-3 node ids), generated at
  /// `step_time` (the ns-3 time of the step's start). At most 255 paths reach ns-3 (its cluster
  /// index is 8 bits): the strongest 255 are kept, the number dropped is returned.
  int SetPaths(uint32_t bs_node, uint32_t car_node, ns3::Time step_time,
               std::vector<LinkPath> paths);

  ns3::Ptr<const ChannelMatrix> GetChannel(ns3::Ptr<const ns3::MobilityModel> aMob,
                                           ns3::Ptr<const ns3::MobilityModel> bMob,
                                           ns3::Ptr<const ns3::PhasedArrayModel> aAntenna,
                                           ns3::Ptr<const ns3::PhasedArrayModel> bAntenna) override;
  ns3::Ptr<const ChannelParams> GetParams(ns3::Ptr<const ns3::MobilityModel> aMob,
                                          ns3::Ptr<const ns3::MobilityModel> bMob) const override;

  /// Matrices built so far (a cache hit builds none): for tests.
  int matricesBuilt() const { return matrices_built_; }

  void SetFrequency(double hz) { frequency_hz_ = hz; }
  double GetFrequency() const { return frequency_hz_; }

 private:
  struct Link {
    ns3::Time generated;
    std::vector<LinkPath> paths;
    ns3::Ptr<ChannelParams> params;
    ns3::Ptr<const ChannelMatrix> matrix;  ///< cache of this step, or null
    std::pair<uint32_t, uint32_t> matrix_antennas{0, 0};
  };
  /// The link of two node ids and whether `a` is the BS.
  const Link* find(uint32_t a_node, uint32_t b_node, bool* a_is_bs) const;

  std::map<std::pair<uint32_t, uint32_t>, Link> links_;  ///< key (BS node, car node)
  double frequency_hz_ = 73e9;
  int matrices_built_ = 0;
};

}  // namespace canyon::ns3adapter
