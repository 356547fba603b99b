#pragma once
// Figures as PNG through gnuplot (Debian's gnuplot-nox): each figure is written as a self-contained
// gnuplot script (its data inline) beside the PNG, so a user can restyle and re-render it.
#include <filesystem>
#include <string>
#include <vector>

namespace darwin::experiment {

struct PlotSeries {
  std::string title;
  std::vector<double> x, y;
  std::vector<double> z;              // surface panels only: z over the grid (x, y)
  std::string style = "linespoints";  // gnuplot "with" style: lines, points, linespoints, steps
};

struct PlotPanel {
  std::string title, xlabel, ylabel;
  std::vector<PlotSeries> series;
  std::vector<std::string> xtic_labels;  // if set: category axis, label i at x = i
  bool y_from_zero = false;              // y axis starts at 0 (magnitudes)
  // A surface z(x, y) as a colour map with contours (its first series; points ordered x-major, a
  // grid), instead of lines; zlabel names z.
  bool surface = false;
  std::string zlabel;
};

struct PlotFigure {
  std::string title;
  std::vector<PlotPanel> panels;
  int columns = 1;  // panels per row
  int width_px = 1000, height_px = 700;
};

// Writes <png minus .png>.gp and runs gnuplot on it. Empty on success, else one line saying why (a
// missing gnuplot names the package to install). Never throws.
std::string render_plot(const PlotFigure& figure, const std::filesystem::path& png, const std::string& gnuplot = "gnuplot");

}  // namespace darwin::experiment
