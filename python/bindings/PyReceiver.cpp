#include "PyReceiver.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

namespace py = pybind11;

namespace canyon::python {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A 2-vector from any sequence of two numbers.
Eigen::Vector2d vector2(const py::handle& v, const std::string& key) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
  if (!a || a.size() != 2)
    throw std::invalid_argument("estimates['" + key + "']: expected 2 numbers (x, y) in m");
  return {a.at(0), a.at(1)};
}

}  // namespace

const cosim::ReceiverStepInput& StepInputView::get() const {
  if (!input)
    throw std::runtime_error(
        "the receiver's input is only valid during its step() call (copy what you keep)");
  return *input;
}

py::dict factsDict(const cosim::ReceiverFacts& f) {
  py::dict d;
  py::list bss;
  for (int b = 0; b < f.num_base_stations; ++b) {
    const radio::BsArray& bs = f.base_stations[static_cast<std::size_t>(b)];
    py::dict j;
    j["position_world_m"] =
        py::make_tuple(bs.position_world_m.x(), bs.position_world_m.y(), bs.position_world_m.z());
    j["boresight_az_world_rad"] = bs.boresight_az_world_rad;
    j["columns"] = bs.shape.columns;
    j["rows"] = bs.shape.rows;
    bss.append(j);
  }
  d["base_stations"] = bss;
  py::list arrays;
  for (const radio::RoofArray& a : f.ego_arrays.arrays) {
    py::dict j;
    j["name"] = a.name;
    j["offset_vehicle_m"] = py::make_tuple(a.offset_vehicle_m.x(), a.offset_vehicle_m.y());
    j["boresight_yaw_vehicle_rad"] = a.boresight_yaw_vehicle_rad;
    arrays.append(j);
  }
  d["ego_arrays"] = arrays;
  d["ego_array_height_m"] = f.ego_arrays.height_m;
  d["ego_array_columns"] = f.ego_arrays.shape.columns;
  d["ego_array_rows"] = f.ego_arrays.shape.rows;
  const radio::RadioOptions& r = f.radio;
  py::dict radio;
  radio["carrier_hz"] = r.carrier_hz;
  radio["wavelength_m"] = r.wavelength_m();
  radio["bandwidth_hz"] = r.bandwidth_hz;
  radio["sample_period_s"] = r.sample_period_s;
  radio["num_streams"] = r.num_streams;
  radio["num_pilots"] = r.num_pilots;
  radio["num_taps"] = r.num_taps;
  radio["rolloff"] = r.rolloff;
  radio["tx_power_dbm"] = r.tx_power_dbm;
  radio["noise_variance_w"] = r.noiseVarianceW();
  radio["num_measurements"] = r.num_measurements;
  radio["num_measurements_acquisition"] = r.num_measurements_acquisition;
  radio["timing_guard_s"] = r.timing_guard_s;
  d["radio"] = radio;
  d["dt_s"] = f.dt_s;
  d["road_direction_rad"] = f.road_direction_rad;
  d["orientation_mode"] = f.orientation_mode;
  return d;
}

PyReceiver::PyReceiver(py::object object, const cosim::ReceiverFacts& facts)
    : object_(std::move(object)), facts_(facts) {
  if (!py::hasattr(object_, "step"))
    throw std::invalid_argument("a receiver needs a method step(measurements)");
  name_ = py::hasattr(object_, "name")
              ? py::str(object_.attr("name")).cast<std::string>()
              : py::str(object_.get_type().attr("__name__")).cast<std::string>();
  if (py::hasattr(object_, "num_paths")) num_paths_ = object_.attr("num_paths").cast<int>();
  if (num_paths_ < 1 || num_paths_ > 64)
    throw std::invalid_argument("receiver '" + name_ + "': num_paths = " +
                                std::to_string(num_paths_) + ", allowed [1, 64]");
  py::object request = py::none();
  if (py::hasattr(object_, "start")) request = object_.attr("start")(factsDict(facts_));
  setRequest(request);
}

void PyReceiver::setRequest(const py::handle& request) {
  const radio::RadioOptions& r = facts_.radio;
  const radio::UraShape bs_shape = facts_.base_stations[0].shape;
  const radio::UraShape ego_shape = facts_.ego_arrays.shape;
  py::object beams = py::none(), windows = py::none();
  if (!request.is_none()) {
    if (!py::isinstance<py::dict>(request))
      throw std::invalid_argument(
          "the request must be None or a dict with 'beams' and / or 'windows'");
    const py::dict d = py::reinterpret_borrow<py::dict>(request);
    for (const auto& [k, v] : d) {
      const std::string key = py::str(k);
      if (key == "beams")
        beams = py::reinterpret_borrow<py::object>(v);
      else if (key == "windows")
        windows = py::reinterpret_borrow<py::object>(v);
      else
        throw std::invalid_argument("request key '" + key + "': allowed beams, windows");
    }
  }
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    py::object b = beams.is_none() ? py::object(py::none()) : py::object(beams[py::int_(a)]);
    if (b.is_none()) {
      next_.beam_plans[0][a] = radio::BeamPlan::initialAccess(r.num_measurements_acquisition,
                                                              r.num_streams, bs_shape, ego_shape);
    } else {
      const auto dirs = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(b);
      if (!dirs || dirs.ndim() != 2 || dirs.shape(1) != 4)
        throw std::invalid_argument("request['beams'][" + std::to_string(a) +
                                    "]: expected K x 4 (dod_az, dod_el, doa_az, doa_el) rad, "
                                    "local to the BS array and the ego array, or None");
      std::vector<radio::PathDirections> est;
      for (py::ssize_t k = 0; k < dirs.shape(0); ++k)
        est.push_back({{dirs.at(k, 0), dirs.at(k, 1)}, {dirs.at(k, 2), dirs.at(k, 3)}});
      next_.beam_plans[0][a] =
          radio::BeamPlan::tracking(est, r.num_measurements, r.num_streams, bs_shape, ego_shape);
    }
    py::object w = windows.is_none() ? py::object(py::none()) : py::object(windows[py::int_(a)]);
    next_.windows[0][a] = w.is_none() ? radio::ReceiveWindow::acquisition()
                                      : radio::ReceiveWindow::at(w.cast<double>());
  }
}

cosim::ReceiverEstimates PyReceiver::readEstimates(const py::handle& estimates) {
  pose_ = tracker::ReceiverOutput{};
  pose_.compensation_heading_rad = kNaN;
  pose_.vochat_heading_rad = kNaN;
  cosim::ReceiverEstimates e;
  e.pose = &pose_;
  if (estimates.is_none()) return e;
  if (!py::isinstance<py::dict>(estimates))
    throw std::invalid_argument("the estimates must be None or a dict (docs/python.md)");
  const py::dict d = py::reinterpret_borrow<py::dict>(estimates);
  py::object z = py::none(), detected = py::none();
  for (const auto& [k, v] : d) {
    const std::string key = py::str(k);
    if (v.is_none()) continue;
    if (key == "position_m" || key == "fused_m") {
      pose_.fused_valid = true;
      pose_.fused_m = vector2(v, key);
    } else if (key == "heading_rad" || key == "fused_heading_rad") {
      pose_.fused_heading_rad = v.cast<double>();
    } else if (key == "wls_m") {
      pose_.wls_ok = true;
      pose_.wls_m = vector2(v, key);
    } else if (key == "clock_error_s") {
      pose_.clock_error_s = v.cast<double>();
      pose_.fused_clock_error_s = pose_.clock_error_s;
    } else if (key == "ekf_m") {
      pose_.ekf_valid = true;
      pose_.ekf_m = vector2(v, key);
    } else if (key == "ekf_heading_rad") {
      pose_.ekf_heading_rad = v.cast<double>();
    } else if (key == "ukf_m") {
      pose_.ukf_valid = true;
      pose_.ukf_m = vector2(v, key);
    } else if (key == "vpchat_m") {
      pose_.vpchat_valid = true;
      pose_.vpchat_m = vector2(v, key);
    } else if (key == "vochat_heading_rad") {
      pose_.vochat_valid = true;
      pose_.vochat_heading_rad = v.cast<double>();
    } else if (key == "compensation_heading_rad") {
      pose_.compensation_heading_rad = v.cast<double>();
    } else if (key == "selected_array") {
      pose_.selected_array = v.cast<int>();
    } else if (key == "z") {
      z = py::reinterpret_borrow<py::object>(v);
    } else if (key == "detected") {
      detected = py::reinterpret_borrow<py::object>(v);
    } else {
      throw std::invalid_argument(
          "estimates key '" + key +
          "': allowed position_m, heading_rad, clock_error_s, wls_m, ekf_m, ekf_heading_rad, "
          "ukf_m, vpchat_m, fused_m, fused_heading_rad, vochat_heading_rad, "
          "compensation_heading_rad, selected_array, z, detected");
    }
  }
  if (pose_.fused_valid && !std::isfinite(pose_.fused_heading_rad)) pose_.fused_heading_rad = kNaN;
  if (z.is_none()) return e;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    py::object za = z[py::int_(a)];
    if (za.is_none()) continue;
    const auto m = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(za);
    const std::string where = "estimates['z'][" + std::to_string(a) + "]";
    if (!m || m.ndim() != 2 || m.shape(1) != tracker::kZColumns)
      throw std::invalid_argument(where +
                                  ": expected N x 6 [|alpha|, t, aoa_az, aoa_el, "
                                  "aod_az, aod_el]");
    if (m.shape(0) > num_paths_)
      throw std::invalid_argument(
          where + ": " + std::to_string(m.shape(0)) +
          " rows, more than the receiver's num_paths = " + std::to_string(num_paths_));
    tracker::ArrayChannelEstimate& ce = channels_[static_cast<std::size_t>(a)];
    const int n = static_cast<int>(m.shape(0));
    ce.z = tracker::ZMatrix::Constant(num_paths_, tracker::kZColumns, kNaN);
    ce.paths.assign(static_cast<std::size_t>(num_paths_), tracker::PathEstimate{});
    std::vector<double> det;  // empty: every row detected
    py::object da = detected.is_none() ? py::object(py::none()) : py::object(detected[py::int_(a)]);
    if (!da.is_none()) {
      det = da.cast<std::vector<double>>();
      if (static_cast<int>(det.size()) != n)
        throw std::invalid_argument("estimates['detected'][" + std::to_string(a) +
                                    "]: " + std::to_string(det.size()) + " entries for " +
                                    std::to_string(n) + " rows of z");
    }
    ce.num_detected = 0;
    for (int i = 0; i < n; ++i) {
      for (int c = 0; c < tracker::kZColumns; ++c) ce.z(i, c) = m.at(i, c);
      const bool on = det.empty() ? true : det[static_cast<std::size_t>(i)] != 0.0;
      ce.paths[static_cast<std::size_t>(i)].detected = on;
      ce.num_detected += on ? 1 : 0;
    }
    ce.status =
        ce.num_detected > 0 ? tracker::FMompStatus::kOk : tracker::FMompStatus::kNoPathDetected;
    e.channels[static_cast<std::size_t>(a)] = &ce;
  }
  return e;
}

cosim::ReceiverEstimates PyReceiver::step(const cosim::ReceiverStepInput& input) {
  const auto t0 = std::chrono::steady_clock::now();
  py::object view = py::cast(StepInputView{&input});
  py::object result;
  try {
    result = object_.attr("step")(view);
  } catch (...) {
    view.cast<StepInputView&>().input = nullptr;
    throw;
  }
  view.cast<StepInputView&>().input = nullptr;
  if (!py::isinstance<py::tuple>(result) || py::len(result) != 2)
    throw std::invalid_argument("step() must return (estimates, request)");
  const auto t = py::reinterpret_borrow<py::tuple>(result);
  cosim::ReceiverEstimates e = readEstimates(t[0]);
  setRequest(t[1]);
  stage_.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return e;
}

cosim::ReceiverRequest PyReceiver::nextRequest() {
  return std::move(next_);
}

}  // namespace canyon::python
