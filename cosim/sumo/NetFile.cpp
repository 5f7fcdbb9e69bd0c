#include "cosim/sumo/NetFile.h"

#include <tinyxml2.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

#include "cosim/config/ConfigSchema.h"

namespace canyon::cosim {
namespace {

// The <net> element of a SUMO network file, read into `doc`; a ConfigError names the file.
const tinyxml2::XMLElement* loadNet(const std::string& net_file, tinyxml2::XMLDocument* doc) {
  if (doc->LoadFile(net_file.c_str()) != tinyxml2::XML_SUCCESS)
    throw ConfigError(net_file + ": cannot read the SUMO network (" + std::string(doc->ErrorStr()) +
                      ")");
  const tinyxml2::XMLElement* net = doc->FirstChildElement("net");
  if (!net) throw ConfigError(net_file + ": not a SUMO network (no <net>)");
  return net;
}

// A lane's shape attribute "x,y x,y ..." (x,y,z accepted, z ignored); a ConfigError names
// `where` and the malformed point.
std::vector<Eigen::Vector2d> parsePoints(const char* text, const std::string& where) {
  std::vector<Eigen::Vector2d> out;
  std::istringstream shape(text ? text : "");
  for (std::string point; shape >> point;) {
    double x = 0, y = 0;
    if (std::sscanf(point.c_str(), "%lf,%lf", &x, &y) != 2)
      throw ConfigError(where + ": malformed shape point '" + point + "'");
    out.emplace_back(x, y);
  }
  return out;
}

// parsePoints, with at least two points (a lane the ego can drive).
std::vector<Eigen::Vector2d> parseLaneShape(const char* text, const std::string& where) {
  std::vector<Eigen::Vector2d> out = parsePoints(text, where);
  if (out.size() < 2) throw ConfigError(where + " has no shape");
  return out;
}

}  // namespace

std::vector<NetLane> readNetLanes(const std::string& net_file, const std::string& edge) {
  tinyxml2::XMLDocument doc;
  const tinyxml2::XMLElement* net = loadNet(net_file, &doc);
  for (const tinyxml2::XMLElement* e = net->FirstChildElement("edge"); e;
       e = e->NextSiblingElement("edge")) {
    if (!e->Attribute("id", edge.c_str())) continue;
    std::vector<NetLane> lanes;
    for (const tinyxml2::XMLElement* l = e->FirstChildElement("lane"); l;
         l = l->NextSiblingElement("lane")) {
      NetLane out;
      out.index = l->IntAttribute("index", -1);
      out.speed_mps = l->DoubleAttribute("speed", 0.0);
      out.shape_m =
          parseLaneShape(l->Attribute("shape"), net_file + ": lane " + std::to_string(out.index) +
                                                    " of edge '" + edge + "'");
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
  const tinyxml2::XMLElement* net = loadNet(net_file, &doc);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const tinyxml2::XMLElement* e = net->FirstChildElement("edge"); e;
       e = e->NextSiblingElement("edge"))
    for (const tinyxml2::XMLElement* l = e->FirstChildElement("lane"); l;
         l = l->NextSiblingElement("lane")) {
      const std::string id = l->Attribute("id") ? l->Attribute("id") : "?";
      for (const Eigen::Vector2d& p :
           parsePoints(l->Attribute("shape"), net_file + ": lane '" + id + "'")) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    }
  if (!(lo.array() <= hi.array()).all())
    throw ConfigError(net_file + ": the network has no lane with a shape");
  *min_m = lo;
  *max_m = hi;
}

std::vector<NetLaneShape> readNetLaneShapes(const std::string& net_file) {
  tinyxml2::XMLDocument doc;
  const tinyxml2::XMLElement* net = loadNet(net_file, &doc);
  std::vector<NetLaneShape> out;
  for (const tinyxml2::XMLElement* e = net->FirstChildElement("edge"); e;
       e = e->NextSiblingElement("edge")) {
    const bool internal = e->Attribute("function", "internal");
    for (const tinyxml2::XMLElement* l = e->FirstChildElement("lane"); l;
         l = l->NextSiblingElement("lane")) {
      NetLaneShape lane;
      lane.id = l->Attribute("id") ? l->Attribute("id") : "?";
      lane.internal = internal;
      l->QueryDoubleAttribute("width", &lane.width_m);
      lane.shape_m = parsePoints(l->Attribute("shape"), net_file + ": lane '" + lane.id + "'");
      if (lane.shape_m.size() >= 2) out.push_back(std::move(lane));
    }
  }
  return out;
}

NetLane readNetLane(const std::string& net_file, const std::string& edge, int lane) {
  std::vector<NetLane> lanes = readNetLanes(net_file, edge);
  if (lane < 0 || lane >= static_cast<int>(lanes.size()))
    throw ConfigError("ego.lane = " + std::to_string(lane) + ": allowed 0.." +
                      std::to_string(lanes.size() - 1) + " (the lanes of edge '" + edge + "' in " +
                      net_file + ")");
  return std::move(lanes[lane]);
}

namespace {

struct Connection {
  std::string from, to, via;
  int from_lane = -1, to_lane = -1;
};

}  // namespace

const RouteLanePiece& RouteLane::pieceAt(double s_m) const {
  for (const RouteLanePiece& p : pieces)
    if (s_m < p.s_end_m) return p;
  return pieces.back();
}

RouteLane readRouteLane(const std::string& net_file, const std::vector<std::string>& route,
                        int first_lane) {
  if (route.empty()) throw ConfigError("scenario.route: no edge");
  tinyxml2::XMLDocument doc;
  const tinyxml2::XMLElement* net = loadNet(net_file, &doc);
  struct Lane {
    std::string edge;
    int index = -1;
    bool internal = false;
    const char* shape = nullptr;
    double speed_mps = 0.0;
  };
  std::map<std::string, Lane> lanes;  // by lane id
  std::map<std::string, bool> edges;  // edge id -> internal
  for (const tinyxml2::XMLElement* e = net->FirstChildElement("edge"); e;
       e = e->NextSiblingElement("edge")) {
    const std::string id = e->Attribute("id") ? e->Attribute("id") : "";
    const bool internal = e->Attribute("function", "internal");
    edges[id] = internal;
    for (const tinyxml2::XMLElement* l = e->FirstChildElement("lane"); l;
         l = l->NextSiblingElement("lane"))
      if (l->Attribute("id"))
        lanes[l->Attribute("id")] = {id, l->IntAttribute("index", -1), internal,
                                     l->Attribute("shape"), l->DoubleAttribute("speed", 0.0)};
  }
  std::vector<Connection> connections;
  for (const tinyxml2::XMLElement* c = net->FirstChildElement("connection"); c;
       c = c->NextSiblingElement("connection")) {
    Connection k;
    k.from = c->Attribute("from") ? c->Attribute("from") : "";
    k.to = c->Attribute("to") ? c->Attribute("to") : "";
    k.via = c->Attribute("via") ? c->Attribute("via") : "";
    k.from_lane = c->IntAttribute("fromLane", -1);
    k.to_lane = c->IntAttribute("toLane", -1);
    connections.push_back(std::move(k));
  }
  for (const std::string& edge : route) {
    const auto it = edges.find(edge);
    if (it == edges.end())
      throw ConfigError("scenario.route: no edge '" + edge + "' in " + net_file);
    if (it->second)
      throw ConfigError("scenario.route: edge '" + edge + "' is a junction's internal edge (" +
                        net_file + "); list the normal edges only");
  }

  RouteLane out;
  auto append = [&](const std::string& lane_id) {
    const Lane& lane = lanes.at(lane_id);
    const std::vector<Eigen::Vector2d> shape =
        parseLaneShape(lane.shape, net_file + ": lane '" + lane_id + "'");
    RouteLanePiece piece{lane_id, lane.edge, lane.index, lane.internal, lane.speed_mps, 0.0, 0.0};
    piece.s_begin_m = out.pieces.empty() ? 0.0 : out.pieces.back().s_end_m;
    double s = piece.s_begin_m;
    for (const Eigen::Vector2d& p : shape) {
      // Consecutive lanes share their joint point (to SUMO's 0.01 mm precision).
      if (!out.shape_m.empty() && (p - out.shape_m.back()).norm() < 1e-3) continue;
      if (!out.shape_m.empty()) s += (p - out.shape_m.back()).norm();
      out.shape_m.push_back(p);
    }
    piece.s_end_m = s;
    out.pieces.push_back(std::move(piece));
  };
  const std::string first_id = route.front() + "_" + std::to_string(first_lane);
  if (first_lane < 0 || !lanes.count(first_id)) {
    int n = 0;
    while (lanes.count(route.front() + "_" + std::to_string(n))) ++n;
    throw ConfigError("ego.lane = " + std::to_string(first_lane) + ": allowed 0.." +
                      std::to_string(n - 1) + " (the lanes of edge '" + route.front() + "' in " +
                      net_file + ")");
  }
  append(first_id);
  for (std::size_t i = 1; i < route.size(); ++i) {
    // From the current lane to the next edge, through the junction's internal lanes: the
    // connection from a normal lane names its first internal lane (via), the connection from
    // that internal lane the next one, until a connection without via reaches the edge.
    std::string from = out.pieces.back().edge_id;
    int from_lane = out.pieces.back().lane_index;
    const std::string to = route[i];
    for (int hops = 0;; ++hops) {
      const Connection* found = nullptr;
      for (const Connection& c : connections)
        if (c.from == from && c.from_lane == from_lane && c.to == to) {
          found = &c;
          break;
        }
      if (!found || hops > 16)
        throw ConfigError("scenario.route: no connection from lane " +
                          std::to_string(out.pieces.back().lane_index) + " of edge '" +
                          route[i - 1] + "' to edge '" + to + "' in " + net_file +
                          " (choose another ego.lane or route)");
      if (found->via.empty()) {
        const std::string next = to + "_" + std::to_string(found->to_lane);
        if (!lanes.count(next))
          throw ConfigError(net_file + ": a connection names lane '" + next + "', not in the net");
        append(next);
        break;
      }
      if (!lanes.count(found->via))
        throw ConfigError(net_file + ": a connection names internal lane '" + found->via +
                          "', not in the net");
      append(found->via);
      from = lanes.at(found->via).edge;
      from_lane = lanes.at(found->via).index;
    }
  }
  return out;
}

}  // namespace canyon::cosim
