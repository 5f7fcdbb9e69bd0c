#pragma once

#include <sstream>
#include <string>
#include <vector>

// Reading back the project's own CSV files (ego.csv, traffic.csv): comma-separated fields, no
// quoting (the recorders write no comma inside a field), a header line naming the columns.
namespace canyon::cosim {

/// The fields of one line.
inline std::vector<std::string> splitCsvFields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string field; std::getline(ss, field, ',');) out.push_back(field);
  return out;
}

/// Index of the column `name` in a header's fields, -1 when there is none.
inline int csvColumn(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

}  // namespace canyon::cosim
