#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "channel/raytrace/SceneLoader.h"

// What the scene loader assumed (BuildingsReport::warnings), for the user: one line per kind
// of assumption. A real OpenStreetMap town has hundreds of footprints without a height; one line
// each would bury everything else cosim prints.
namespace canyon::cosim {

/// The warnings grouped by their reason (the text after "polygon 'id' (line N): "), in
/// first-seen order: a reason of at most `max_listed` polygons keeps one line per warning, a
/// more frequent one becomes "N polygons (e.g. 'a' (line 3), 'b' (line 9), ...): reason".
std::vector<std::string> groupedSceneWarnings(const channel::BuildingsReport& report,
                                              int max_listed = 3);

/// Prints groupedSceneWarnings(report), each line as "<prefix>: <file>: <line>".
void printSceneWarnings(std::ostream& out, const std::string& prefix, const std::string& file,
                        const channel::BuildingsReport& report);

}  // namespace canyon::cosim
