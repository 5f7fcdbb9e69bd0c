#pragma once

#include <string>
#include <vector>

#include "channel/raytrace/Scene.h"

// Reads the static scene from a SUMO additional file of polygons (see
// scenarios/urban_canyon/canyon.poly.xml): every <poly> is a building footprint,
//   <poly id="south_0" shape="x,y x,y ...">
//     <param key="height" value="22.0"/>      required, metres, > 0
//     <param key="material" value="concrete"/> optional (default concrete), ITU-R P.2040 name
//   </poly>
// The shape may repeat its first point to close the ring and may have either winding; x,y,z
// triples are accepted (z ignored). Bad input throws std::runtime_error naming the file, the
// polygon id and what is allowed.
namespace canyon::channel {

/// Parses the buildings of a polygon file's text; `source_name` names it in error messages.
std::vector<Building> parseBuildingsXml(const std::string& xml_text,
                                        const std::string& source_name);

/// Reads and parses a polygon file.
std::vector<Building> loadBuildings(const std::string& poly_path);

/// A scene made of the ground and the buildings of a polygon file.
Scene loadScene(const std::string& poly_path);

}  // namespace canyon::channel
