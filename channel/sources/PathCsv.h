#pragma once

#include <ostream>

#include "channel/Path.h"
#include "channel/raytrace/Scene.h"

// The traced paths of one step as CSV, one row per path:
//   array,order,delay_s,power_dbm,phase_deg,aod_az_deg,aod_el_deg,aoa_az_deg,aoa_el_deg,interactions
// array is the index in EgoArrayLayout::arrays; power_dbm = tx_power_dbm + 20 log10 |gain|;
// phase_deg = arg(gain); interactions in travel order, '|' separated, each
// "kind:surface_id@(x;y;z)" in metres (no surface id for the ground), e.g.
//   building:3@(120.000;-24.000;3.210)|ground@(125.000;-10.000;0.000)
// With a scene the face's label is added after the id, in brackets:
//   building:3[south_2/wall1]@(...), vehicle:57[veh4/left]@(...).
// A reflection is written as above; a diffuse-scattering tile or a diffracting edge point is
// prefixed by its mechanism: diffuse>building:3[...]@(...), diffraction>vehicle:57[...]@(...)
// (readers: no prefix = reflection, as in files written before the mechanisms existed).
// Numbers use '.' whatever the locale; no commas inside a field.
namespace canyon::channel {

inline constexpr double kDefaultTxPowerDbm = 45.0;

void writePathsCsv(std::ostream& out, const PathSet& paths, const Scene* scene = nullptr,
                   double tx_power_dbm = kDefaultTxPowerDbm);

/// The header line (without newline).
const char* pathsCsvHeader();

}  // namespace canyon::channel
