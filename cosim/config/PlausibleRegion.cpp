#include "cosim/config/PlausibleRegion.h"

#include <cstdio>
#include <sstream>

#include "channel/raytrace/SceneLoader.h"
#include "cosim/config/ConfigSchema.h"
#include "cosim/config/CosimConfig.h"
#include "cosim/sumo/NetFile.h"

namespace canyon::cosim {

tracker::PlausibleRegion scenarioPlausibleRegion(const ScenarioFiles& files, double margin_m) {
  tracker::PlausibleRegion r;
  readNetBounds(files.net_file, &r.min_m, &r.max_m);
  if (!files.buildings_file.empty()) {
    std::vector<channel::Building> buildings;
    try {
      buildings = channel::loadBuildings(files.buildings_file, files.building_tags);
    } catch (const std::runtime_error& e) {
      throw ConfigError(std::string("scenario.buildings_file: ") + e.what());
    }
    for (const channel::Building& b : buildings)
      for (const Eigen::Vector2d& p : b.footprint_world_m) {
        r.min_m = r.min_m.cwiseMin(p);
        r.max_m = r.max_m.cwiseMax(p);
      }
  }
  r.min_m.array() -= margin_m;
  r.max_m.array() += margin_m;
  return r;
}

tracker::PlausibleRegion plausibleRegionOf(const std::string& text, const ScenarioFiles& files) {
  if (text == "auto") return scenarioPlausibleRegion(files);
  tracker::PlausibleRegion r;
  if (text == "none") return r;  // the whole plane: no gate
  char tail = 0;
  if (std::sscanf(text.c_str(), " %lf , %lf , %lf , %lf %c", &r.min_m.x(), &r.min_m.y(),
                  &r.max_m.x(), &r.max_m.y(), &tail) != 4 ||
      !r.min_m.allFinite() || !r.max_m.allFinite() || !(r.min_m.array() < r.max_m.array()).all())
    throw ConfigError("tracker.plausible_region_m = '" + text +
                      "': allowed: auto, none, or XMIN,YMIN,XMAX,YMAX [m] (finite, XMIN < XMAX, "
                      "YMIN < YMAX)");
  return r;
}

tracker::PlausibleRegion plausibleRegionOf(const CosimConfig& config) {
  return plausibleRegionOf(config.tracker.plausible_region_m, config.scenario);
}

std::string plausibleRegionText(const tracker::PlausibleRegion& region) {
  std::ostringstream os;
  os.precision(10);
  os << region.min_m.x() << ',' << region.min_m.y() << ',' << region.max_m.x() << ','
     << region.max_m.y();
  return os.str();
}

}  // namespace canyon::cosim
