#pragma once

#include <array>
#include <complex>
#include <vector>

// Plain types shared by the ns-3 side (C++17: ns-3.37's headers do not compile as C++20) and the
// cosim side of the adapter (C++20) of docs/ns3.md. World frame of the scenario (x east, y north,
// z up, metres); ns-3 uses the same axes. Directions: azimuth counter-clockwise from +x,
// elevation up from the horizontal, radians, each pointing away from its own array along the
// path (channel::Path's convention).
namespace canyon::ns3adapter {

inline constexpr int kNumCarArrays = 4;  ///< front, back, right, left (radio::EgoArrayLayout)

struct WorldDirection {
  double az_rad = 0.0;
  double el_rad = 0.0;
};

/// One path BS array -> car array: channel::Path without its interactions.
struct LinkPath {
  /// Complex baseband gain at f_c: received / transmitted amplitude with the element patterns of
  /// both ends and the carrier phase exp(-j 2 pi f_c tau) included, array factors excluded.
  std::complex<double> gain{0.0, 0.0};
  double delay_s = 0.0;  ///< absolute time of flight
  WorldDirection aod;    ///< at the BS
  WorldDirection aoa;    ///< at the car array
};

/// A beam pair: the directions the BS and the car array point at (world frame).
struct BeamPair {
  bool valid = false;
  WorldDirection bs;
  WorldDirection car;
};

/// One car array at one step.
struct CarArrayStep {
  std::array<double, 3> position_world_m{};  ///< array centre
  double boresight_az_world_rad = 0.0;       ///< heading + the array's yaw
  std::vector<LinkPath> paths;
  BeamPair tracker;  ///< the tracker's beams (its strongest detected path), or invalid
  BeamPair genie;    ///< the best pair over the true paths' directions (truth)
  /// cosim's own |w^H H f|^2 at f_c with these beams (H = sum_n g_n a_r,n a_t,n^H, the
  /// synthesizer's channel; canyon::radio steering vectors); NaN when the pair is invalid.
  double cosim_gain_tracker = 0.0;
  double cosim_gain_genie = 0.0;
};

/// One step of the drive.
struct LinkStep {
  int step = 0;
  double time_s = 0.0;  ///< cosim's (SUMO's) clock
  double speed_mps = 0.0;
  double heading_rad = 0.0;
  std::array<double, 2> ego_xy_m{};
  std::array<double, 3> velocity_world_mps{};  ///< speed along the heading
  std::array<CarArrayStep, kNumCarArrays> arrays;
};

/// The static facts of the link (from the run's configuration).
struct LinkGeometry {
  std::array<double, 3> bs_position_world_m{};
  double bs_boresight_az_world_rad = 0.0;
  int bs_columns = 16, bs_rows = 16;
  int car_columns = 12, car_rows = 12;
  double carrier_hz = 73e9;
  double tx_power_dbm = 45.0;
  double noise_temperature_k = 290.0;
  double noise_figure_db = 0.0;
  double dt_s = 0.01;
};

}  // namespace canyon::ns3adapter
