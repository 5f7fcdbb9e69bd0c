#include "adapters/ns3/ArraySpectrumPhy.h"

#include <stdexcept>

namespace canyon::ns3adapter {

ns3::TypeId ArraySpectrumPhy::GetTypeId() {
  static ns3::TypeId tid = ns3::TypeId("canyon::ArraySpectrumPhy")
                               .SetParent<ns3::SpectrumPhy>()
                               .SetGroupName("Spectrum")
                               .AddConstructor<ArraySpectrumPhy>();
  return tid;
}

void ArraySpectrumPhy::Transmit(ns3::Ptr<ns3::SpectrumValue> psd, ns3::Time duration) {
  if (!channel_) throw std::logic_error("ArraySpectrumPhy::Transmit: no channel");
  auto params = ns3::Create<ns3::SpectrumSignalParameters>();
  params->psd = psd;
  params->duration = duration;
  params->txPhy = this;
  params->txAntenna = nullptr;  // the phased array is found through GetAntenna()
  channel_->StartTx(params);
}

void ArraySpectrumPhy::StartRx(ns3::Ptr<ns3::SpectrumSignalParameters> params) {
  if (rx_) rx_(params->psd);
}

void ArraySpectrumPhy::DoDispose() {
  device_ = nullptr;
  mobility_ = nullptr;
  channel_ = nullptr;
  array_ = nullptr;
  rx_ = nullptr;
  ns3::SpectrumPhy::DoDispose();
}

}  // namespace canyon::ns3adapter
