#pragma once

#include <string>

#include "cosim/sumo/TrafficOptions.h"
#include "tracker/localization/LocalizationTypes.h"

// The receiver's plausible region of the vehicle centre (tracker::PlausibleRegion), a fact of the
// scenario's map: key tracker.plausible_region_m, "auto" (the default), "none" (the whole plane,
// no gate) or "XMIN,YMIN,XMAX,YMAX" in metres. "auto" is the bounding box of the net's lane shapes
// (scenario.net_file) and the buildings' footprints (scenario.buildings_file), grown by
// kPlausibleRegionMarginM on every side; loadCosimConfig() resolves it to the four numbers, so
// config.ini and a record's configuration carry the box and a replay needs no scenario file.
namespace canyon::cosim {

struct CosimConfig;

/// Margin around the map's bounding box, m: a vehicle's centre is on a lane (half a lane width
/// and a vehicle's half length from the centrelines at the network's ends), and the gate is
/// meant to catch fixes metres to kilometres off, not to trim the road.
inline constexpr double kPlausibleRegionMarginM = 10.0;

/// The map's box with the margin: net lanes and building footprints. Throws ConfigError naming
/// the file that cannot be read.
tracker::PlausibleRegion scenarioPlausibleRegion(const ScenarioFiles& files,
                                                 double margin_m = kPlausibleRegionMarginM);

/// The region `text` (a tracker.plausible_region_m value) names; "auto" reads the scenario files.
/// Throws ConfigError naming the key, the value and what is allowed.
tracker::PlausibleRegion plausibleRegionOf(const std::string& text, const ScenarioFiles& files);

/// The region of `config` (config.tracker.plausible_region_m).
tracker::PlausibleRegion plausibleRegionOf(const CosimConfig& config);

/// "XMIN,YMIN,XMAX,YMAX" of a region, as tracker.plausible_region_m reads it back.
std::string plausibleRegionText(const tracker::PlausibleRegion& region);

}  // namespace canyon::cosim
