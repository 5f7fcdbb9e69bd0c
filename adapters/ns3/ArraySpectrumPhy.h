#pragma once

#include <functional>

#include <ns3/mobility-model.h>
#include <ns3/net-device.h>
#include <ns3/phased-array-model.h>
#include <ns3/spectrum-channel.h>
#include <ns3/spectrum-phy.h>
#include <ns3/spectrum-signal-parameters.h>

// The smallest SpectrumPhy with a phased array: no PHY of ns-3.37's packages returns a
// PhasedArrayModel from GetAntenna(), which is what makes MultiModelSpectrumChannel apply its
// PhasedArraySpectrumPropagationLossModel (here ThreeGppSpectrumPropagationLossModel over
// CanyonPathChannelModel). It transmits a given PSD and hands every received PSD to a callback.
namespace canyon::ns3adapter {

class ArraySpectrumPhy : public ns3::SpectrumPhy {
 public:
  static ns3::TypeId GetTypeId();
  using RxCallback = std::function<void(ns3::Ptr<const ns3::SpectrumValue> psd)>;

  void SetArray(ns3::Ptr<ns3::PhasedArrayModel> array) { array_ = array; }
  void SetRxSpectrumModel(ns3::Ptr<const ns3::SpectrumModel> model) { rx_model_ = model; }
  void SetRxCallback(RxCallback cb) { rx_ = std::move(cb); }
  /// Sends `psd` (W/Hz per band) for `duration` on the channel, now.
  void Transmit(ns3::Ptr<ns3::SpectrumValue> psd, ns3::Time duration);

  void SetDevice(ns3::Ptr<ns3::NetDevice> d) override { device_ = d; }
  ns3::Ptr<ns3::NetDevice> GetDevice() const override { return device_; }
  void SetMobility(ns3::Ptr<ns3::MobilityModel> m) override { mobility_ = m; }
  ns3::Ptr<ns3::MobilityModel> GetMobility() const override { return mobility_; }
  void SetChannel(ns3::Ptr<ns3::SpectrumChannel> c) override { channel_ = c; }
  ns3::Ptr<const ns3::SpectrumModel> GetRxSpectrumModel() const override { return rx_model_; }
  ns3::Ptr<ns3::Object> GetAntenna() const override { return array_; }
  void StartRx(ns3::Ptr<ns3::SpectrumSignalParameters> params) override;

 protected:
  void DoDispose() override;

 private:
  ns3::Ptr<ns3::NetDevice> device_;
  ns3::Ptr<ns3::MobilityModel> mobility_;
  ns3::Ptr<ns3::SpectrumChannel> channel_;
  ns3::Ptr<const ns3::SpectrumModel> rx_model_;
  ns3::Ptr<ns3::PhasedArrayModel> array_;
  RxCallback rx_;
};

}  // namespace canyon::ns3adapter
