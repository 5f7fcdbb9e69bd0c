#pragma once

#include <string>
#include <vector>

#include "channel/raytrace/BuildingTags.h"
#include "channel/raytrace/Scene.h"

// Reads the static scene from a SUMO additional file of polygons (see
// scenarios/urban_canyon/canyon.poly.xml): every <poly> without a type, or of a type that
// starts with "building", is a building footprint,
//   <poly id="south_0" type="building" shape="x,y x,y ...">
//     <param key="height" value="22.0"/>      metres (or an OSM length: "22 m", "72 ft")
//     <param key="material" value="concrete"/> optional (default concrete), ITU-R P.2040 name
//   </poly>
// polyconvert's OpenStreetMap output (--all-attributes) works as it is: other types (land use,
// water) are skipped, the height may come from building:height or building:levels, the
// material from building:material (BuildingTags.h), and a multipolygon's inner ring that
// polyconvert writes as a polygon of its own is dropped as a courtyard.
// The shape may repeat its first point to close the ring and may have either winding; x,y,z
// triples are accepted (z ignored). Bad input throws std::runtime_error naming the file, the
// polygon id and what is allowed.
namespace canyon::channel {

/// What a load skipped or assumed, each naming the polygon.
struct BuildingsReport {
  std::vector<std::string> skipped;   ///< "id (why)": non-building polygons, courtyards
  std::vector<std::string> warnings;  ///< assumed heights and materials, dropped courtyards
};

/// Parses the buildings of a polygon file's text; `source_name` names it in error messages.
std::vector<Building> parseBuildingsXml(const std::string& xml_text, const std::string& source_name,
                                        const BuildingTagOptions& tag_options = {},
                                        BuildingsReport* report = nullptr);

/// Reads and parses a polygon file.
std::vector<Building> loadBuildings(const std::string& poly_path,
                                    const BuildingTagOptions& tag_options = {},
                                    BuildingsReport* report = nullptr);

/// A scene made of the ground and the buildings of a polygon file.
Scene loadScene(const std::string& poly_path, const BuildingTagOptions& tag_options = {},
                BuildingsReport* report = nullptr);

}  // namespace canyon::channel
