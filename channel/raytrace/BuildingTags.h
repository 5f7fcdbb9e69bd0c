#pragma once

#include <string>
#include <string_view>

#include "channel/raytrace/Material.h"

// A building's height and material from the tags OpenStreetMap puts on its footprint, as
// polyconvert --all-attributes keeps them (<param key="building:levels" value="5"/>):
//   height          "12", "12 m", "12.5m", "40 ft", "40'", "12'6\"" (OSM's length syntax)
//   building:height the same, when height is absent
//   building:levels storeys above ground (roof:levels not counted), times level_height_m
// and building:material (else building:facade:material) mapped to an ITU-R P.2040-3 class.
namespace canyon::channel {

struct BuildingTagOptions {
  /// Height of one storey for building:levels, m (3 m: the usual convention of OSM tools).
  double level_height_m = 3.0;
  /// Height of a footprint that no tag gives one, m; 0: none, such a footprint is an error.
  double default_height_m = 0.0;

  bool IsValid(std::string* why) const;
};

/// Parses an OSM length in metres: a number with an optional unit m, km, ft or mi, or feet and
/// inches as 12'6". False when the text is none of these or the length is not finite.
bool parseOsmLength_m(std::string_view text, double* out_m);

/// Maps an OSM building:material value (glass, concrete, brick, stone, metal, steel, wood,
/// timber_framing, plaster, ...; any case) to a P.2040 class. Stone and masonry map to brick,
/// plaster to concrete (a plaster skin on masonry or concrete). False when unknown.
bool materialFromOsm(std::string_view osm_value, MaterialId* out);

}  // namespace canyon::channel
