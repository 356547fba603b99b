#pragma once
// Reading darwin-sim's ground-truth CSV (and darwin-walk's log) in tests and benches: a file as numeric
// columns by name, and the two verdicts every walking check starts from (how far, did it fall).
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace darwin::sim::apptest {

// A CSV file as numeric columns by name (non-numeric cells read as NaN).
struct Table {
  std::map<std::string, std::vector<double>> columns;
  std::size_t rows = 0;
  const std::vector<double>& col(const std::string& name) const {
    const auto it = columns.find(name);
    if (it == columns.end()) throw std::runtime_error("no column " + name);
    return it->second;
  }
};

inline Table read_csv(const std::filesystem::path& path) {
  Table t;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return t;
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string n; std::getline(hs, n, ',');) names.push_back(n);
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::size_t i = 0;
    for (std::string cell; i < names.size(); ++i) {
      if (!std::getline(ls, cell, ',')) cell.clear();
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      t.columns[names[i]].push_back(end != cell.c_str() ? v : std::nan(""));
    }
    ++t.rows;
  }
  return t;
}

// Trunk displacement between the first and last ground-truth rows in the robot's initial heading
// frame, and the heading change, unwrapped. NaN without rows.
struct Progress {
  double forward = NAN, left = NAN, heading = NAN;
};
inline Progress progress(const Table& truth) {
  const auto &x = truth.col("base_x"), &y = truth.col("base_y"), &yaw = truth.col("yaw");
  if (x.empty()) return {};
  const double dx = x.back() - x.front(), dy = y.back() - y.front(), y0 = yaw.front();
  double turned = 0;
  for (std::size_t i = 1; i < yaw.size(); ++i) turned += std::remainder(yaw[i] - yaw[i - 1], 2 * std::numbers::pi);
  return {std::cos(y0) * dx + std::sin(y0) * dy, -std::sin(y0) * dx + std::cos(y0) * dy, turned};
}

inline bool fell(const Table& truth) {
  for (double f : truth.col("fallen"))
    if (f == 1.0) return true;
  return false;
}

}  // namespace darwin::sim::apptest
