#include "cosim/sumo/NetFile.h"

#include <tinyxml2.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <sstream>

#include "cosim/config/ConfigSchema.h"

namespace canyon::cosim {

std::vector<NetLane> readNetLanes(const std::string& net_file, const std::string& edge) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(net_file.c_str()) != tinyxml2::XML_SUCCESS)
    throw ConfigError(net_file + ": cannot read the SUMO network (" + std::string(doc.ErrorStr()) +
                      ")");
  const tinyxml2::XMLElement* net = doc.FirstChildElement("net");
  if (!net) throw ConfigError(net_file + ": not a SUMO network (no <net>)");
  for (const tinyxml2::XMLElement* e = net->FirstChildElement("edge"); e;
       e = e->NextSiblingElement("edge")) {
    if (!e->Attribute("id", edge.c_str())) continue;
    std::vector<NetLane> lanes;
    for (const tinyxml2::XMLElement* l = e->FirstChildElement("lane"); l;
         l = l->NextSiblingElement("lane")) {
      NetLane out;
      out.index = l->IntAttribute("index", -1);
      out.speed_mps = l->DoubleAttribute("speed", 0.0);
      const std::string where =
          net_file + ": lane " + std::to_string(out.index) + " of edge '" + edge + "'";
      std::istringstream shape(l->Attribute("shape") ? l->Attribute("shape") : "");
      for (std::string point; shape >> point;) {
        double x = 0, y = 0;
        if (std::sscanf(point.c_str(), "%lf,%lf", &x, &y) != 2)
          throw ConfigError(where + ": malformed shape point '" + point + "'");
        out.shape_m.emplace_back(x, y);
      }
      if (out.shape_m.size() < 2) throw ConfigError(where + " has no shape");
      lanes.push_back(std::move(out));
    }
    std::sort(lanes.begin(), lanes.end(),
              [](const NetLane& a, const NetLane& b) { return a.index < b.index; });
    for (std::size_t i = 0; i < lanes.size(); ++i)
      if (lanes[i].index != static_cast<int>(i))
        throw ConfigError(net_file + ": the lanes of edge '" + edge + "' are not indexed 0..n-1");
    if (lanes.empty()) throw ConfigError(net_file + ": edge '" + edge + "' has no lanes");
    return lanes;
  }
  throw ConfigError("scenario.edge_id = '" + edge + "': no such edge in " + net_file);
}

void readNetBounds(const std::string& net_file, Eigen::Vector2d* min_m, Eigen::Vector2d* max_m) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(net_file.c_str()) != tinyxml2::XML_SUCCESS)
    throw ConfigError(net_file + ": cannot read the SUMO network (" + std::string(doc.ErrorStr()) +
                      ")");
  const tinyxml2::XMLElement* net = doc.FirstChildElement("net");
  if (!net) throw ConfigError(net_file + ": not a SUMO network (no <net>)");
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const tinyxml2::XMLElement* e = net->FirstChildElement("edge"); e;
       e = e->NextSiblingElement("edge"))
    for (const tinyxml2::XMLElement* l = e->FirstChildElement("lane"); l;
         l = l->NextSiblingElement("lane")) {
      std::istringstream shape(l->Attribute("shape") ? l->Attribute("shape") : "");
      for (std::string point; shape >> point;) {
        double x = 0, y = 0;
        if (std::sscanf(point.c_str(), "%lf,%lf", &x, &y) != 2)
          throw ConfigError(net_file + ": lane '" +
                            std::string(l->Attribute("id") ? l->Attribute("id") : "?") +
                            "': malformed shape point '" + point + "'");
        lo = lo.cwiseMin(Eigen::Vector2d(x, y));
        hi = hi.cwiseMax(Eigen::Vector2d(x, y));
      }
    }
  if (!(lo.array() <= hi.array()).all())
    throw ConfigError(net_file + ": the network has no lane with a shape");
  *min_m = lo;
  *max_m = hi;
}

NetLane readNetLane(const std::string& net_file, const std::string& edge, int lane) {
  std::vector<NetLane> lanes = readNetLanes(net_file, edge);
  if (lane < 0 || lane >= static_cast<int>(lanes.size()))
    throw ConfigError("ego.lane = " + std::to_string(lane) + ": allowed 0.." +
                      std::to_string(lanes.size() - 1) + " (the lanes of edge '" + edge + "' in " +
                      net_file + ")");
  return std::move(lanes[lane]);
}

}  // namespace canyon::cosim
