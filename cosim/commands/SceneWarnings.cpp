#include "cosim/commands/SceneWarnings.h"

#include <cstddef>

namespace canyon::cosim {

std::vector<std::string> groupedSceneWarnings(const channel::BuildingsReport& report,
                                              int max_listed) {
  struct Group {
    std::string reason;
    std::vector<std::string> whats;  ///< "polygon 'id'" of each warning
    std::vector<std::string> lines;  ///< the warnings as written
  };
  std::vector<Group> groups;
  for (const std::string& w : report.warnings) {
    // "polygon 'id' (line N): reason"; a warning without that form is a group of its own.
    const std::size_t colon = w.find(": ");
    const bool tagged = w.rfind("polygon '", 0) == 0 && colon != std::string::npos;
    const std::string reason = tagged ? w.substr(colon + 2) : w;
    Group* g = nullptr;
    for (Group& x : groups)
      if (x.reason == reason) g = &x;
    if (g == nullptr) g = &groups.emplace_back(Group{reason, {}, {}});
    g->whats.push_back(tagged ? w.substr(0, colon) : w);
    g->lines.push_back(w);
  }
  std::vector<std::string> out;
  for (const Group& g : groups) {
    if (static_cast<int>(g.lines.size()) <= max_listed) {
      out.insert(out.end(), g.lines.begin(), g.lines.end());
      continue;
    }
    std::string line = std::to_string(g.lines.size()) + " polygons (e.g. ";
    for (int i = 0; i < max_listed; ++i) {
      const std::string& what = g.whats[static_cast<std::size_t>(i)];
      line += (i ? ", " : "") + (what.rfind("polygon ", 0) == 0 ? what.substr(8) : what);
    }
    out.push_back(line + "): " + g.reason);
  }
  return out;
}

void printSceneWarnings(std::ostream& out, const std::string& prefix, const std::string& file,
                        const channel::BuildingsReport& report) {
  for (const std::string& line : groupedSceneWarnings(report))
    out << prefix << ": " << file << ": " << line << "\n";
}

}  // namespace canyon::cosim
