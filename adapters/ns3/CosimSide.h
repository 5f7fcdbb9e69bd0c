#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "adapters/ns3/LinkTypes.h"

// The cosim half of the adapter (C++20 inside, C++17 header): what ns-3 gets from a run, as the
// plain types of LinkTypes.h. Truth (paths, pose) goes to ns-3 as the simulated world; the
// tracker's beams are its own (its strongest detected path of the step); the genie's are chosen
// from the true paths. cosim's own beamformed gain is computed with canyon::radio's steering
// vectors, independently of the ns-3 side: the cross-check of docs/ns3.md.
namespace canyon::ns3adapter {

/// A bad file, key or value (exit code 2).
class BadInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// SIGINT / SIGTERM stopped cosim's loop (exit code 128 + signal); nothing was committed.
class Interrupted : public std::runtime_error {
 public:
  Interrupted(const std::string& what, int signal_number)
      : std::runtime_error(what), signal_(signal_number) {}
  int signalNumber() const { return signal_; }

 private:
  int signal_;
};

struct RunSteps {
  LinkGeometry geometry;
  std::vector<LinkStep> steps;
};

/// Replay input: a run directory's records.h5 (or the file itself), its one trajectory.
/// Throws BadInput naming the file.
RunSteps readRunRecords(const std::string& run_dir_or_file);

struct LockstepRequest {
  std::string config_file;
  std::vector<std::string> sets;  ///< key=value overrides, as cosim run --set
  std::string run_dir;            ///< cosim's run directory (new or empty)
};

/// cosim's closed loop (SUMO, ray tracer, radio, tracker) into `run_dir`, calling
/// `on_geometry` once before the first step and `on_step` after every step, before SUMO
/// advances. Throws BadInput on a configuration error, Interrupted on SIGINT / SIGTERM; returns
/// false when SUMO stopped the run early (records up to then kept).
bool runLockstep(const LockstepRequest& request,
                 const std::function<void(const LinkGeometry&)>& on_geometry,
                 const std::function<void(const LinkStep&)>& on_step);

/// cosim's |w^H H(f_c + df) f|^2 for one car array at a step, H = sum_n g_n exp(-j 2 pi df tau_n)
/// a_r,n a_t,n^H (canyon::radio), w and f the unit-norm steering vectors of `beams`; NaN when
/// the pair is invalid. `heading_rad`: the car's (the arrays' orientation).
double cosimBeamformedGain(const LinkGeometry& geometry, int array, double heading_rad,
                           const std::vector<LinkPath>& paths, const BeamPair& beams,
                           double frequency_offset_hz = 0.0);

}  // namespace canyon::ns3adapter
