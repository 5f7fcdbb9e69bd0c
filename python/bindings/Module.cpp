// canyon_cosim._core: the co-simulation from Python (docs/python.md). Scenario loading with the
// cosim validation, the closed loop step by step, truth and measurements as numpy arrays (views
// where the layout allows), `trace` for one pose, and receivers written in Python in the loop.
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>

#include "PyReceiver.h"
#include "channel/raytrace/ImageMethodTracer.h"
#include "channel/raytrace/SceneLoader.h"
#include "cosim/commands/RunCommand.h"
#include "cosim/config/ConfigSchema.h"
#include "cosim/config/CosimConfig.h"
#include "cosim/config/ResourcePaths.h"
#include "cosim/loop/ReceiverLoop.h"
#include "cosim/records/SummaryFile.h"

namespace py = pybind11;
using namespace canyon;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The override list of `set`: None, a list of "key=value", or a dict {key: value}.
std::vector<std::string> overridesOf(const py::object& set) {
  std::vector<std::string> out;
  if (set.is_none()) return out;
  if (py::isinstance<py::dict>(set)) {
    for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(set)) {
      std::string value;
      if (py::isinstance<py::bool_>(v))
        value = v.cast<bool>() ? "true" : "false";
      else
        value = py::str(v).cast<std::string>();
      out.push_back(py::str(k).cast<std::string>() + "=" + value);
    }
    return out;
  }
  if (py::isinstance<py::str>(set)) return {set.cast<std::string>()};
  for (const py::handle& h : set) out.push_back(py::str(h).cast<std::string>());
  return out;
}

/// Padded (4 x P) arrays of a path set, NaN beyond each array's count (order -1), with a mask.
py::dict pathsDict(const channel::PathSet& paths) {
  std::size_t p = 0;
  for (const auto& v : paths) p = std::max(p, v.size());
  const py::ssize_t A = radio::kNumEgoArrays, P = static_cast<py::ssize_t>(p);
  py::array_t<std::complex<double>> gain({A, P});
  py::array_t<double> delay({A, P}), aod_az({A, P}), aod_el({A, P}), aoa_az({A, P}), aoa_el({A, P});
  py::array_t<int> order({A, P}), count({A});
  py::array_t<bool> mask({A, P});
  auto g = gain.mutable_unchecked<2>();
  auto d = delay.mutable_unchecked<2>();
  auto daz = aod_az.mutable_unchecked<2>(), del = aod_el.mutable_unchecked<2>();
  auto aaz = aoa_az.mutable_unchecked<2>(), ael = aoa_el.mutable_unchecked<2>();
  auto o = order.mutable_unchecked<2>();
  auto m = mask.mutable_unchecked<2>();
  auto c = count.mutable_unchecked<1>();
  for (py::ssize_t a = 0; a < A; ++a) {
    const auto& v = paths[static_cast<std::size_t>(a)];
    c(a) = static_cast<int>(v.size());
    for (py::ssize_t i = 0; i < P; ++i) {
      const bool on = i < static_cast<py::ssize_t>(v.size());
      const channel::Path* q = on ? &v[static_cast<std::size_t>(i)] : nullptr;
      g(a, i) = on ? q->gain : std::complex<double>(kNaN, kNaN);
      d(a, i) = on ? q->delay_s : kNaN;
      daz(a, i) = on ? q->aod_az_rad : kNaN;
      del(a, i) = on ? q->aod_el_rad : kNaN;
      aaz(a, i) = on ? q->aoa_az_rad : kNaN;
      ael(a, i) = on ? q->aoa_el_rad : kNaN;
      o(a, i) = on ? q->order : -1;
      m(a, i) = on;
    }
  }
  py::dict out;
  out["gain"] = gain;
  out["delay_s"] = delay;
  out["aod_az_rad"] = aod_az;
  out["aod_el_rad"] = aod_el;
  out["aoa_az_rad"] = aoa_az;
  out["aoa_el_rad"] = aoa_el;
  out["order"] = order;
  out["mask"] = mask;
  out["count"] = count;
  return out;
}

/// The receivers of a run from Python arguments: `receiver` None (ours) or a Python object;
/// `beside` a list of Python objects and / or "canyon" (ours).
cosim::RunReceivers receiversOf(const py::object& receiver, const py::object& beside,
                                const cosim::CosimConfig& config) {
  const cosim::ReceiverFacts facts = cosim::receiverFacts(config, config.bs);
  cosim::RunReceivers r;
  if (!receiver.is_none()) {
    if (py::isinstance<py::str>(receiver) && receiver.cast<std::string>() == "canyon")
      r.primary = std::make_unique<cosim::ReceiverLoop>(config, config.bs);
    else
      r.primary = std::make_unique<python::PyReceiver>(receiver, facts);
  }
  std::vector<std::string> names{r.primary ? r.primary->name() : "canyon"};
  if (!beside.is_none())
    for (const py::handle& h : beside) {
      if (py::isinstance<py::str>(h)) {
        if (h.cast<std::string>() != "canyon")
          throw std::invalid_argument("beside: '" + h.cast<std::string>() +
                                      "': a string names our receiver, 'canyon'");
        r.beside.push_back(std::make_unique<cosim::ReceiverLoop>(config, config.bs));
      } else {
        r.beside.push_back(
            std::make_unique<python::PyReceiver>(py::reinterpret_borrow<py::object>(h), facts));
      }
      const std::string n = r.beside.back()->name();
      if (std::find(names.begin(), names.end(), n) != names.end())
        throw std::invalid_argument("beside: two receivers named '" + n +
                                    "' (give one a `name` attribute)");
      names.push_back(n);
    }
  return r;
}

/// A run driven from Python: cosim::ScenarioRun plus what Python reads of it.
class Simulation {
 public:
  Simulation(const std::string& config_file, const py::object& set, const std::string& out,
             bool overwrite, const py::object& receiver, const py::object& beside, bool quiet) {
    std::string effective;
    config_ = cosim::loadCosimConfig(config_file, overridesOf(set), &effective);
    if (!receiver.is_none() && !config_.tracker.enabled)
      throw cosim::ConfigError(
          "tracker.enabled = false: a receiver needs the loop's measurements (set it true)");
    run_ = std::make_unique<cosim::ScenarioRun>(config_, effective,
                                                cosim::RunOutput{out, overwrite, quiet},
                                                receiversOf(receiver, beside, config_));
  }

  /// One step; false when the run had ended.
  bool step() {
    if (!run_->running()) return false;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    run_->step();
    return true;
  }
  bool running() const { return run_->running(); }
  py::object finish() {
    if (!finished_) {
      result_ = run_->finish();
      finished_ = true;
    }
    return py::module_::import("json").attr("loads")(cosim::summaryFileText(run_->summary()));
  }
  int steps() const { return static_cast<int>(run_->tracking().record().steps.size()); }
  const cosim::TrajectoryStep& recordStep(int k) const {
    const auto& s = run_->tracking().record().steps;
    if (k < 0) k += static_cast<int>(s.size());
    if (k < 0 || k >= static_cast<int>(s.size()))
      throw py::index_error("step " + std::to_string(k) + ": the run has " +
                            std::to_string(s.size()) + " steps");
    return s[static_cast<std::size_t>(k)];
  }
  const radio::Measurements& measurements() const {
    return run_->tracking().channelStage().measurements();
  }
  const cosim::CosimConfig& config() const { return config_; }
  const cosim::RunResult& result() const { return result_; }
  int numPaths() const { return run_->tracking().record().num_paths; }

 private:
  cosim::CosimConfig config_;
  std::unique_ptr<cosim::ScenarioRun> run_;
  cosim::RunResult result_;
  bool finished_ = false;
};

py::dict estimatesDict(const cosim::TrajectoryStep& s, int n) {
  py::dict d;
  const py::ssize_t A = radio::kNumEgoArrays, N = n;
  py::array_t<double> z({A, N, static_cast<py::ssize_t>(tracker::kZColumns)});
  py::array_t<bool> det({A, N});
  auto zz = z.mutable_unchecked<3>();
  auto dd = det.mutable_unchecked<2>();
  for (py::ssize_t a = 0; a < A; ++a)
    for (py::ssize_t i = 0; i < N; ++i) {
      const bool have = i < s.z[a].rows();
      for (int c = 0; c < tracker::kZColumns; ++c) zz(a, i, c) = have ? s.z[a](i, c) : kNaN;
      dd(a, i) = i < static_cast<py::ssize_t>(s.z_detected[a].size()) && s.z_detected[a][i];
    }
  d["z"] = z;
  d["z_detected"] = det;
  d["selected_array"] = s.selected_array;
  auto fix = [&](const char* name, const cosim::PositionFix& f) {
    d[(std::string(name) + "_valid").c_str()] = f.valid;
    d[(std::string(name) + "_xy_m").c_str()] = f.xy_m;
  };
  fix("wls", s.wls);
  d["wls_clock_error_s"] = s.wls_clock_error_s;
  fix("ekf", s.ekf);
  fix("ukf", s.ukf);
  fix("vpchat", s.vpchat);
  fix("fused", s.fused);
  d["fused_heading_rad"] = s.fused_heading_rad;
  d["vochat_valid"] = s.vochat_valid;
  d["vochat_heading_rad"] = s.vochat_heading_rad;
  d["compensation_heading_rad"] = s.compensation_heading_rad;
  return d;
}

py::dict trace(const std::string& config_file, const py::object& set, double x_m, double y_m,
               double heading_rad, int order) {
  cosim::CosimConfig config = cosim::loadCosimConfig(config_file, overridesOf(set));
  if (order >= 0) {
    if (order > channel::kMaxReflectionOrder)
      throw cosim::ConfigError("order " + std::to_string(order) + ": allowed 0..3");
    config.raytrace.max_order = order;
  }
  channel::ImageMethodTracer tracer(
      channel::loadScene(config.scenario.buildings_file, config.scenario.building_tags), config.bs,
      config.ego_arrays, config.raytrace);
  channel::TrafficSnapshot snap;
  snap.ego.center_world_m = Eigen::Vector2d(x_m, y_m);
  snap.ego.heading_rad = heading_rad;
  channel::PathSet paths;
  tracer.paths(snap, &paths);
  return pathsDict(paths);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "canyon-cosim from Python: the closed loop, its truth and measurements, receivers";
  static py::exception<cosim::ConfigError> config_error(m, "ConfigError", PyExc_ValueError);
  static py::exception<cosim::ReceiverFailure> receiver_error(m, "ReceiverError",
                                                              PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const cosim::ConfigError& e) {
      config_error(e.what());
    } catch (const cosim::ReceiverFailure& e) {
      receiver_error(e.what());
    }
  });

  py::class_<radio::ArrayMeasurements>(m, "ArrayMeasurements",
                                       "One ego array's measurements (radio/Measurements.h); "
                                       "arrays are read-only views, valid for the step")
      .def_readonly("num_measurements", &radio::ArrayMeasurements::num_measurements)
      .def_readonly("num_streams", &radio::ArrayMeasurements::num_streams)
      .def_readonly("num_pilots", &radio::ArrayMeasurements::num_pilots)
      .def_readonly("y_whitened", &radio::ArrayMeasurements::y_whitened)
      .def_readonly("combiners_whitened", &radio::ArrayMeasurements::combiners_whitened)
      .def_readonly("precoders", &radio::ArrayMeasurements::precoders)
      .def_readonly("precoders_horizontal", &radio::ArrayMeasurements::precoders_horizontal)
      .def_readonly("precoders_vertical", &radio::ArrayMeasurements::precoders_vertical)
      .def_readonly("combiners_horizontal", &radio::ArrayMeasurements::combiners_horizontal)
      .def_readonly("combiners_vertical", &radio::ArrayMeasurements::combiners_vertical)
      .def_readonly("whitening", &radio::ArrayMeasurements::whitening)
      .def_readonly("window_start_rx_s", &radio::ArrayMeasurements::window_start_rx_s)
      .def_readonly("window_acquired", &radio::ArrayMeasurements::window_acquired);

  py::class_<radio::Measurements>(m, "Measurements",
                                  "A step's measurements of the four arrays (views, no copies)")
      .def_readonly("step", &radio::Measurements::step)
      .def_readonly("time_s", &radio::Measurements::time_s)
      .def_property_readonly(
          "arrays",
          [](py::object self) {
            const auto& ms = self.cast<const radio::Measurements&>();
            py::list l;
            for (const radio::ArrayMeasurements& a : ms.arrays)
              l.append(py::cast(&a, py::return_value_policy::reference_internal, self));
            return l;
          })
      .def_readonly("pilots", &radio::Measurements::pilots)
      .def_readonly("delayed_pilots", &radio::Measurements::delayed_pilots)
      .def_readonly("sqrt_tx_power", &radio::Measurements::sqrt_tx_power)
      .def_readonly("noise_variance_w", &radio::Measurements::noise_variance_w);

  py::class_<python::StepInputView>(
      m, "ReceiverInput",
      "What a receiver's step() gets: the measurements, odometry and time of one step. Valid "
      "during the call only.")
      .def_property_readonly("step", [](const python::StepInputView& v) { return v.get().step; })
      .def_property_readonly("time_s",
                             [](const python::StepInputView& v) { return v.get().time_s; })
      .def_property_readonly(
          "measurements",
          [](const python::StepInputView& v) -> const radio::Measurements& {
            return *v.get().measurements[static_cast<std::size_t>(v.get().serving_bs)];
          },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "measurements_per_bs",
          [](py::object self) {
            const auto& in = self.cast<const python::StepInputView&>().get();
            py::list l;
            for (const radio::Measurements* ms : in.measurements)
              l.append(py::cast(ms, py::return_value_policy::reference_internal, self));
            return l;
          })
      .def_property_readonly("serving_bs",
                             [](const python::StepInputView& v) { return v.get().serving_bs; })
      .def_property_readonly(
          "odometry_speed_mps",
          [](const python::StepInputView& v) { return v.get().odometry.speed_mps; })
      .def_property_readonly(
          "odometry_speed_sd_mps",
          [](const python::StepInputView& v) { return v.get().odometry.speed_sd_mps; })
      .def_property_readonly(
          "odometry_yaw_rate_radps",
          [](const python::StepInputView& v) { return v.get().odometry.yaw_rate_radps; })
      .def_property_readonly(
          "evaluation_heading_rad",
          [](const python::StepInputView& v) -> std::optional<double> {
            const tracker::OrientationInput& o = v.get().orientation;
            if (o.mode != tracker::OrientationMode::kTrueOrientationForEvaluation)
              return std::nullopt;
            return o.heading_rad;
          },
          "tracker.orientation = true_for_evaluation only: the true heading (an evaluation "
          "mode); None otherwise");

  py::class_<Simulation, std::shared_ptr<Simulation>>(m, "_Simulation")
      .def(py::init<const std::string&, const py::object&, const std::string&, bool,
                    const py::object&, const py::object&, bool>(),
           py::arg("config"), py::arg("set"), py::arg("out"), py::arg("overwrite"),
           py::arg("receiver"), py::arg("beside"), py::arg("quiet"))
      .def("step", &Simulation::step)
      .def_property_readonly("running", &Simulation::running)
      .def("finish", &Simulation::finish)
      .def_property_readonly("steps", &Simulation::steps)
      .def_property_readonly("num_paths", &Simulation::numPaths)
      .def_property_readonly("end", [](const Simulation& s) { return s.result().end; })
      .def_property_readonly("end_message",
                             [](const Simulation& s) { return s.result().end_message; })
      .def_property_readonly("ok", [](const Simulation& s) { return s.result().ok; })
      .def_property_readonly("dt_s", [](const Simulation& s) { return s.config().run.dt_s; })
      .def("measurements", &Simulation::measurements, py::return_value_policy::reference_internal)
      .def("record_truth",
           [](const Simulation& s, int k) {
             const cosim::TrajectoryStep& r = s.recordStep(k);
             py::dict d;
             d["step"] = r.step;
             d["time_s"] = r.time_s;
             d["true_xy_m"] = r.true_xy_m;
             d["true_heading_rad"] = r.true_heading_rad;
             d["true_speed_mps"] = r.true_speed_mps;
             d["true_clock_error_s"] = r.true_clock_error_s;
             d["los"] = std::vector<bool>(r.los.begin(), r.los.end());
             return d;
           })
      .def("record_paths",
           [](const Simulation& s, int k) { return pathsDict(s.recordStep(k).true_paths); })
      .def("record_estimates",
           [](const Simulation& s, int k) { return estimatesDict(s.recordStep(k), s.numPaths()); });

  m.def("trace", &trace, py::arg("config"), py::arg("set") = py::none(), py::arg("x_m"),
        py::arg("y_m"), py::arg("heading_rad"), py::arg("order") = -1,
        "The traced paths of the four ego arrays at one pose (no traffic): padded 4 x P arrays");
  m.def(
      "resource_root", [] { return cosim::resourceRoot().string(); },
      "Where the scenarios, models and data are (installed share dir, or the source tree)");
  m.def(
      "config_text",
      [](const std::string& config_file, const py::object& set) {
        std::string effective;
        cosim::loadCosimConfig(config_file, overridesOf(set), &effective);
        return effective;
      },
      py::arg("config"), py::arg("set") = py::none(),
      "The effective configuration (config.ini) of a scenario and overrides; validates");
}
