#pragma once

#include <array>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>

#include "cosim/receiver/Receiver.h"

// A receiver written in Python behind the loop's Receiver interface (cosim/receiver/Receiver.h).
// The Python object has step(measurements) -> (estimates, request) and optionally
// start(facts) -> request, name and num_paths (docs/python.md). What it gets is built from
// ReceiverStepInput and ReceiverFacts only: the interface's truth boundary holds here too.
namespace canyon::python {

/// The view a Python receiver's step() gets: the step's input, valid during the call only.
struct StepInputView {
  const cosim::ReceiverStepInput* input = nullptr;
  const cosim::ReceiverStepInput& get() const;
};

class PyReceiver final : public cosim::Receiver {
 public:
  /// `object`: the Python receiver; `facts`: what it is told before the run.
  PyReceiver(pybind11::object object, const cosim::ReceiverFacts& facts);

  std::string name() const override { return name_; }
  cosim::ReceiverEstimates step(const cosim::ReceiverStepInput& input) override;
  cosim::ReceiverRequest nextRequest() override;
  std::span<const cosim::ReceiverStageTime> lastStageTimes() const override { return {&stage_, 1}; }

 private:
  /// Reads `request` (None, or a dict of "beams" and "windows") into next_.
  void setRequest(const pybind11::handle& request);
  /// Reads the estimates dict into channels_ / pose_.
  cosim::ReceiverEstimates readEstimates(const pybind11::handle& estimates);

  pybind11::object object_;
  cosim::ReceiverFacts facts_;
  std::string name_;
  int num_paths_ = 5;
  cosim::ReceiverRequest next_;
  std::array<tracker::ArrayChannelEstimate, radio::kNumEgoArrays> channels_;
  tracker::ReceiverOutput pose_;
  cosim::ReceiverStageTime stage_{"python_receiver", 0.0};
};

/// The Python dict of `facts` (start()'s argument).
pybind11::dict factsDict(const cosim::ReceiverFacts& facts);

}  // namespace canyon::python
