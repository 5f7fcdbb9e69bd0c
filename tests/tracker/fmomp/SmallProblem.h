#pragma once

#include "channel/radio/ArrayLayout.h"
#include "channel/radio/Constants.h"
#include "channel/radio/RadioOptions.h"
#include "tracker/fmomp/FMompOptions.h"

// The small F-MOMP problem shared by the tests and the benchmark: 4x4 arrays at both ends,
// N_s = 2 streams of Q = 8 pilots, N_d = 4 taps, M = 6 pairs, no noise, a 4 deg angle grid and
// g = 2 neighbours, so OMP and MOMP on the explicit dictionaries stay affordable.
namespace canyon::tracker {

struct SmallRadioProblem {
  radio::RadioOptions radio;
  radio::BsArray bs;
  radio::EgoArrayLayout layout;
  FMompOptions options;
  SmallRadioProblem() {
    radio.num_streams = 2;
    radio.num_pilots = 8;
    radio.hadamard_order = 8;
    radio.pilot_hadamard_rows = {1, 2};
    radio.num_taps = 4;
    radio.num_measurements = 6;
    radio.add_noise = false;
    bs.shape = {4, 4};
    layout.shape = {4, 4};
    options.angle_step_rad = degToRad(4.0);
    options.delay_neighbours = 2;
    options.angle_neighbours = 2;
    options.num_paths = 3;
  }
};

}  // namespace canyon::tracker
