#include "darwin/experiment/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "darwin/experiment/child_process.hpp"

namespace darwin::experiment {

namespace {
// gnuplot strings are double-quoted; escape what would end them.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '\n') {  // a line break in a title
      out += "\\n";
      continue;
    }
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
}  // namespace

std::string render_plot(const PlotFigure& f, const std::filesystem::path& png, const std::string& gnuplot) {
  if (f.panels.empty()) return "plot " + png.string() + ": no panels";
  auto script_path = png;
  script_path.replace_extension(".gp");
  std::ostringstream gp;
  gp.precision(9);
  // Data first, as datablocks: one per series.
  for (std::size_t p = 0; p < f.panels.size(); ++p)
    for (std::size_t s = 0; s < f.panels[p].series.size(); ++s) {
      const auto& ser = f.panels[p].series[s];
      gp << "$d" << p << "_" << s << " << EOD\n";
      if (f.panels[p].surface) {
        // gnuplot's grid format: one block per x value, blocks separated by a blank line.
        for (std::size_t i = 0; i < std::min({ser.x.size(), ser.y.size(), ser.z.size()}); ++i) {
          if (i > 0 && ser.x[i] != ser.x[i - 1]) gp << '\n';
          gp << ser.x[i] << ' ' << ser.y[i] << ' ' << ser.z[i] << '\n';
        }
      } else {
        for (std::size_t i = 0; i < std::min(ser.x.size(), ser.y.size()); ++i)
          if (std::isfinite(ser.x[i]) && std::isfinite(ser.y[i])) gp << ser.x[i] << ' ' << ser.y[i] << '\n';
          else gp << '\n';  // a gap in the line
      }
      gp << "EOD\n";
    }
  const int columns = std::max(1, f.columns);
  const int rows = static_cast<int>((f.panels.size() + columns - 1) / columns);
  gp << "set terminal pngcairo size " << f.width_px << "," << f.height_px << " font \"sans,10\"\n"
     << "set output " << quoted(png.string()) << "\n"
     << "set grid\nset key top left\n"
     << "set multiplot layout " << rows << "," << columns << " title " << quoted(f.title) << "\n";
  for (std::size_t p = 0; p < f.panels.size(); ++p) {
    const auto& panel = f.panels[p];
    gp << "set title " << quoted(panel.title) << "\nset xlabel " << quoted(panel.xlabel) << "\nset ylabel "
       << quoted(panel.ylabel) << "\n";
    if (!panel.xtic_labels.empty()) {
      gp << "set xtics rotate by -30 noenhanced (";  // category names are literal (ss_left_mid)
      for (std::size_t i = 0; i < panel.xtic_labels.size(); ++i) gp << (i ? ", " : "") << quoted(panel.xtic_labels[i]) << ' ' << i;
      gp << ")\nset xrange [-0.5:" << panel.xtic_labels.size() - 0.5 << "]\n";
    } else {
      gp << "set xtics autofreq norotate\nset autoscale x\n";
    }
    gp << (panel.y_from_zero ? "set yrange [0:*]\n" : "set autoscale y\n");
    if (panel.surface) {
      gp << "set view map\nset pm3d at b\nset cblabel " << quoted(panel.zlabel) << "\nunset surface\nsplot ";
      if (panel.series.empty()) gp << "NaN notitle\n";
      else gp << "$d" << p << "_0 using 1:2:3 with pm3d title " << quoted(panel.series[0].title) << "\n";
      gp << "unset view\nunset pm3d\nset surface\n";
      continue;
    }
    gp << "plot ";
    for (std::size_t s = 0; s < panel.series.size(); ++s)
      gp << (s ? ", " : "") << "$d" << p << "_" << s << " using 1:2 with " << panel.series[s].style << " title "
         << quoted(panel.series[s].title);
    if (panel.series.empty()) gp << "NaN notitle";
    gp << "\n";
  }
  gp << "unset multiplot\n";
  {
    std::ofstream out(script_path);
    out << gp.str();
    if (!out.flush()) return "cannot write " + script_path.string();
  }
  const auto dir = png.parent_path().empty() ? std::filesystem::path(".") : png.parent_path();
  // gnuplot is found on PATH by posix_spawn only with a full path; resolve it here.
  std::string exe = gnuplot;
  if (exe.find('/') == std::string::npos) {
    exe.clear();
    if (const char* path = std::getenv("PATH")) {
      std::stringstream ss(path);
      for (std::string d; std::getline(ss, d, ':');)
        if (std::filesystem::exists(std::filesystem::path(d) / gnuplot)) {
          exe = (std::filesystem::path(d) / gnuplot).string();
          break;
        }
    }
    if (exe.empty()) return "gnuplot not found (install Debian's gnuplot-nox; .ci/install-deps does); the figure's script is " + script_path.string();
  }
  ChildProcess proc(exe, {script_path.string()}, dir, "gnuplot");
  if (!proc.ok()) return proc.error();
  const int rc = proc.wait(std::chrono::seconds(60));
  if (rc != 0) {
    auto err = proc.stderr_text();
    if (auto nl = err.find('\n'); nl != std::string::npos) err.resize(nl);
    return "gnuplot failed on " + script_path.string() + " (exit " + std::to_string(rc) + "): " + err;
  }
  std::error_code ec;
  std::filesystem::remove(dir / "gnuplot.out", ec);
  std::filesystem::remove(dir / "gnuplot.err", ec);
  return {};
}

}  // namespace darwin::experiment
