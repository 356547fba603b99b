#include "darwin/experiment/paper_experiment.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "darwin/experiment/child_process.hpp"
#include "darwin/experiment/pair_run.hpp"
#include "darwin/experiment/plot.hpp"
#include "darwin/experiment/push_phases.hpp"
#include "darwin/experiment/run_table.hpp"
#include "darwin/experiment/scenario_text.hpp"
#include "text.hpp"

namespace darwin::experiment {

namespace {

std::string fmt(double v) { return text::fmt(v, "%.4g"); }
using text::first_line;

// Columns written together as one CSV (NaN as "nan").
bool write_columns(const std::filesystem::path& path, const std::vector<std::pair<std::string, std::vector<double>>>& cols,
                   const std::string& comment = {}) {
  std::ofstream out(path);
  if (!comment.empty()) {
    std::string line = comment;  // one comment line: a title's line breaks become "; "
    for (std::size_t at; (at = line.find('\n')) != std::string::npos;) line.replace(at, 1, "; ");
    out << "# " << line << '\n';
  }
  for (std::size_t c = 0; c < cols.size(); ++c) out << (c ? "," : "") << cols[c].first;
  out << '\n';
  const std::size_t rows = cols.empty() ? 0 : cols[0].second.size();
  char buf[32];
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      std::snprintf(buf, sizeof buf, "%.9g", cols[c].second[r]);
      out << (c ? "," : "") << buf;
    }
    out << '\n';
  }
  return static_cast<bool>(out.flush());
}

// darwin-walk --print-csv WHAT into out_dir/<name>.csv; its '#' header line into `header`.
std::string print_csv(const PaperExperimentConfig& c, const std::string& what, const std::string& name, Table& table,
                      std::string& header) {
  std::vector<std::string> args{"--print-csv", what};
  if (!c.controller_config.empty()) args.insert(args.end(), {"--config", c.controller_config.string()});
  ChildProcess walk(c.walk_exe, args, c.out_dir, name);
  if (!walk.ok()) return walk.error();
  const int rc = walk.wait(std::chrono::seconds(60));
  const auto out = c.out_dir / (name + ".out"), csv = c.out_dir / (name + ".csv");
  std::error_code ec;
  std::filesystem::remove(c.out_dir / (name + ".err"), ec);
  if (rc != 0) return "darwin-walk --print-csv " + what + " exited " + std::to_string(rc) + ": " + first_line(walk.stderr_text());
  std::filesystem::rename(out, csv, ec);
  if (ec) return "cannot rename " + out.string() + ": " + ec.message();
  std::ifstream in(csv);
  std::getline(in, header);
  if (!header.empty() && header[0] == '#') header = header.substr(header.find_first_not_of("# "));
  table = read_csv(csv);
  return table.rows ? "" : "darwin-walk --print-csv " + what + " printed no rows";
}

// A value "name = number" in a header line (NaN if absent).
double header_value(const std::string& header, const std::string& name) {
  const auto at = header.find(name + " = ");
  return at == std::string::npos ? NAN : std::strtod(header.c_str() + at + name.size() + 3, nullptr);
}

// One quantity over time on both axes.
struct XySeries {
  std::string title;
  const std::vector<double>&x, &y;
};

// Two panels, x (forward) above y (left), the same series in each, against controller time.
PlotFigure xy_figure(const std::string& title, const std::vector<double>& t, const std::vector<XySeries>& series) {
  PlotFigure plot;
  plot.title = title;
  plot.width_px = 1200, plot.height_px = 800;
  for (int axis = 0; axis < 2; ++axis) {
    PlotPanel p;
    p.title = axis == 0 ? "x (forward)" : "y (left)";
    p.xlabel = "controller time (s)";
    p.ylabel = std::string(axis == 0 ? "x" : "y") + " (m)";
    for (const auto& s : series) p.series.push_back({s.title, t, axis == 0 ? s.x : s.y, {}, "lines"});
    plot.panels.push_back(std::move(p));
  }
  return plot;
}

// The walking figure: ZMP reference (plan), measured ZMP (true CoP) and true COM, x and y, over the walk.
PaperFigure walking_figure(const PaperExperimentConfig& c, const std::string& name, const std::string& title,
                           const PairRunResult& r) {
  PaperFigure fig{name, c.out_dir / (name + ".png"), c.out_dir / (name + ".csv"), title, {}};
  const auto& tr = r.controller.col("t_run");
  const auto& phase = r.controller.col("phase");
  const auto &tt = r.truth.col("t"), &force_l = r.truth.col("force_l"), &force_r = r.truth.col("force_r");
  const double period = tr.size() > 1 ? tr[1] - tr[0] : 0.01;
  std::vector<double> t, ref_x, ref_y, cop_x, cop_y, com_x, com_y;
  bool walking = false;
  for (std::size_t k = 0; k < tr.size(); ++k) {
    walking = walking || phase[k] != 0;
    if (!walking) continue;
    // The ground-truth row written after this period's bulk read.
    const auto at = std::lower_bound(tt.begin(), tt.end(), tr[k] + period - 1e-6) - tt.begin();
    if (static_cast<std::size_t>(at) >= tt.size()) break;
    const auto i = static_cast<std::size_t>(at);
    const bool contact = force_l[i] + force_r[i] >= 1.0;
    t.push_back(tr[k]);
    ref_x.push_back(r.controller.col("zmp_ref_x")[k]), ref_y.push_back(r.controller.col("zmp_ref_y")[k]);
    cop_x.push_back(contact ? r.truth.col("cop_x")[i] : NAN), cop_y.push_back(contact ? r.truth.col("cop_y")[i] : NAN);
    com_x.push_back(r.truth.col("com_x")[i]), com_y.push_back(r.truth.col("com_y")[i]);
  }
  if (!write_columns(fig.csv, {{"t_s", t}, {"zmp_ref_x", ref_x}, {"zmp_ref_y", ref_y}, {"cop_true_x", cop_x},
                               {"cop_true_y", cop_y}, {"com_true_x", com_x}, {"com_true_y", com_y}},
                     title + "; the common start frame (x forward, m)")) {
    fig.error = "cannot write " + fig.csv.string();
    return fig;
  }
  fig.error = render_plot(xy_figure(title, t, {{"ZMP reference (plan)", ref_x, ref_y},
                                              {"measured ZMP (true CoP, ground truth)", cop_x, cop_y},
                                              {"COM (ground truth)", com_x, com_y}}),
                          fig.png);
  return fig;
}

}  // namespace

std::string check(const PaperExperimentConfig& c) {
  for (const auto* exe : {&c.sim_exe, &c.walk_exe})
    if (exe->empty() || !std::filesystem::exists(*exe)) return (exe->empty() ? std::string("(unset)") : *exe) + ": no such program";
  if (c.base_scenario.empty() || !std::filesystem::exists(c.base_scenario))
    return "base scenario " + c.base_scenario.string() + ": no such file";
  if (!c.controller_config.empty() && !std::filesystem::exists(c.controller_config))
    return "controller config " + c.controller_config.string() + ": no such file";
  if (c.out_dir.empty()) return "need an output folder";
  if (!(c.walk_s >= 4)) return "the walk must last at least 4 s (the push comes 1.5 s after the first step)";
  if (!(c.push_impulse_Ns > 0) || !(c.push_duration_s > 0)) return "the push needs a positive impulse and duration";
  const auto d = push_direction(c.push_direction);
  if (d[0] == 0 && d[1] == 0) return "push direction '" + c.push_direction + "': expected +y, -y, +x or -x";
  return {};
}

PaperExperimentResult run_paper_experiment(const PaperExperimentConfig& c, const std::function<void(const std::string&)>& progress) {
  PaperExperimentResult result;
  if (auto err = check(c); !err.empty()) {
    result.error = err;
    return result;
  }
  std::error_code ec;
  std::filesystem::create_directories(c.out_dir, ec);
  if (ec) {
    result.error = "cannot create " + c.out_dir.string() + ": " + ec.message();
    return result;
  }
  auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  std::string base = load_base_scenario(c.base_scenario, result.error);
  if (!result.error.empty()) return result;

  // Fig. 5: the preview gains the controller computes.
  {
    PaperFigure fig{"fig5_preview_gains", c.out_dir / "fig5_preview_gains.png", c.out_dir / "fig5_preview_gains.csv", {}, {}};
    Table gains;
    std::string header;
    fig.error = print_csv(c, "preview-gains", fig.name, gains, header);
    if (fig.error.empty()) {
      fig.title = "Fig. 5: preview gains G_p(l) against preview time (" + header.substr(0, header.find("; z_c")) + ")";
      PlotFigure plot;
      plot.title = fig.title;
      PlotPanel p;
      p.title = header.substr(header.find("z_c"));
      p.xlabel = "preview time l T (s)";
      p.ylabel = "G_p(l) (m^-1 s^-3 per m of ZMP reference)";
      p.series.push_back({"G_p(l)", gains.col("t_s"), gains.col("gp"), {}, "lines"});
      plot.panels.push_back(p);
      fig.error = render_plot(plot, fig.png);
    }
    result.figures.push_back(fig);
    say("fig5_preview_gains" + (fig.error.empty() ? "" : ": " + fig.error));
  }
  // Fig. 8: the fuzzy output surface.
  {
    PaperFigure fig{"fig8_fuzzy_surface", c.out_dir / "fig8_fuzzy_surface.png", c.out_dir / "fig8_fuzzy_surface.csv", {}, {}};
    Table surface;
    std::string header;
    fig.error = print_csv(c, "fuzzy-surface", fig.name, surface, header);
    if (fig.error.empty()) {
      fig.title = "Fig. 8: supervisory fuzzy output u_s over the trunk acceleration\n(" + header + ")";
      PlotFigure plot;
      plot.title = fig.title;
      plot.columns = 2;
      plot.width_px = 1300, plot.height_px = 600;
      for (const char* axis : {"x", "y"}) {
        PlotPanel p;
        p.title = std::string("u_s on ") + axis;
        p.xlabel = "a_x (m/s^2)";
        p.ylabel = "a_y (m/s^2)";
        p.zlabel = std::string("u_s,") + axis + " (m/s^3)";
        p.surface = true;
        p.series.push_back({std::string("u_s,") + axis, surface.col("a_x"), surface.col("a_y"),
                            surface.col(std::string("u_s_") + axis), "pm3d"});
        plot.panels.push_back(p);
      }
      fig.error = render_plot(plot, fig.png);
    }
    result.figures.push_back(fig);
    say("fig8_fuzzy_surface" + (fig.error.empty() ? "" : ": " + fig.error));
  }

  // Figs 9, 10 (and 6 from the baseline's plan): undisturbed walks; then 11, 12 with the push.
  auto walk = [&](const std::string& tag, const std::string& mode, const std::vector<ScenarioPush>& pushes) {
    PairRunSpec spec;
    spec.sim_exe = c.sim_exe, spec.walk_exe = c.walk_exe;
    spec.dir = c.out_dir / "runs" / tag;
    spec.scenario_yaml = scenario_with_pushes(base, pushes);
    spec.sim_args = c.sim_args;
    if (!c.controller_config.empty()) spec.walk_args = {"--config", c.controller_config.string()};
    spec.walk_args.insert(spec.walk_args.end(), {"--timeout-margin-ms", "200", "--balance", mode, "--walk",
                                                 c.walk_command + "@" + text::fmt(c.walk_s, "%.3f")});
    spec.walk_args.insert(spec.walk_args.end(), c.walk_args.begin(), c.walk_args.end());
    auto r = run_pair(spec);
    if (r.completed && r.walk_exit != 0 && r.walk_exit != 5) {
      r.completed = false;
      r.error = "darwin-walk exited " + std::to_string(r.walk_exit) + ": " + first_line(r.walk_stderr);
    }
    return r;
  };
  const std::string what = "walking " + c.walk_command + " (m/s, m/s, rad/s) for " + fmt(c.walk_s) +
                           " s\ndarwin-walk on darwin-sim's ODE DARwIn-OP over a pty, lockstep";
  PairRunResult undisturbed[2];
  const std::string modes[2] = {c.baseline_mode, c.fuzzy_mode};
  {
    std::thread other([&] { undisturbed[1] = walk("walk-" + modes[1], modes[1], {}); });
    undisturbed[0] = walk("walk-" + modes[0], modes[0], {});
    other.join();
  }
  for (int m = 0; m < 2; ++m) {
    const std::string name = m == 0 ? "fig9_walk_" + modes[0] : "fig10_walk_" + modes[1];
    const std::string title = std::string(m == 0 ? "Fig. 9: " : "Fig. 10: ") + "--balance " + modes[m] + ", " + what + ", no push";
    PaperFigure fig{name, c.out_dir / (name + ".png"), c.out_dir / (name + ".csv"), title, undisturbed[m].error};
    if (undisturbed[m].completed) fig = walking_figure(c, name, title, undisturbed[m]);
    result.figures.push_back(fig);
    say(name + (fig.error.empty() ? "" : ": " + fig.error));
  }
  // Fig. 6: the baseline's plan on the cart-table model (what the preview controller computes; no
  // feedback in the baseline, so it is the model's response whatever the plant does).
  {
    PaperFigure fig{"fig6_cart_table", c.out_dir / "fig6_cart_table.png", c.out_dir / "fig6_cart_table.csv", {}, {}};
    std::string header;  // Fig. 5's CSV states the model's z_c and g
    std::ifstream gains_csv(c.out_dir / "fig5_preview_gains.csv");
    std::getline(gains_csv, header);
    const double zc = header_value(header, "z_c"), g = header_value(header, "g");
    if (!undisturbed[0].completed) fig.error = undisturbed[0].error;
    else if (!std::isfinite(zc) || !std::isfinite(g)) fig.error = "no z_c / g from the preview gains (Fig. 5 failed)";
    else {
      const auto& ctl = undisturbed[0].controller;
      // The cart-table plan: com_cart (without the multibody correction) where the log has it.
      const bool cart = ctl.has("com_cart_x") && ctl.has("com_cart_y");
      const std::string com_x = cart ? "com_cart_x" : "com_ref_x", com_y = cart ? "com_cart_y" : "com_ref_y";
      const auto &tr = ctl.col("t_run"), &phase = ctl.col("phase");
      const double T = tr.size() > 1 ? tr[1] - tr[0] : 0.01;
      std::vector<double> t, rx, ry, zx, zy, cx, cy;
      bool walking = false;
      for (std::size_t k = 1; k + 1 < tr.size(); ++k) {
        walking = walking || phase[k] != 0;
        if (!walking) continue;
        auto model_zmp = [&](const std::string& col) {  // p = c - z_c / g * c'' of the planned COM
          const auto& v = ctl.col(col);
          return v[k] - zc / g * (v[k + 1] - 2 * v[k] + v[k - 1]) / (T * T);
        };
        t.push_back(tr[k]);
        rx.push_back(ctl.col("zmp_ref_x")[k]), ry.push_back(ctl.col("zmp_ref_y")[k]);
        zx.push_back(model_zmp(com_x)), zy.push_back(model_zmp(com_y));
        cx.push_back(ctl.col(com_x)[k]), cy.push_back(ctl.col(com_y)[k]);
      }
      fig.title = "Fig. 6: cart-table model under preview control, " + c.walk_command + " m/s, no disturbance (z_c = " +
                  fmt(zc) + " m)";
      if (!write_columns(fig.csv, {{"t_s", t}, {"zmp_ref_x", rx}, {"zmp_ref_y", ry}, {"zmp_model_x", zx}, {"zmp_model_y", zy},
                                   {"com_model_x", cx}, {"com_model_y", cy}},
                         fig.title + "; model ZMP = c - z_c/g c'' of the planned COM"))
        fig.error = "cannot write " + fig.csv.string();
      else {
        fig.error = render_plot(
            xy_figure(fig.title, t, {{"ZMP reference", rx, ry}, {"model ZMP (cart-table)", zx, zy}, {"COM (model)", cx, cy}}),
            fig.png);
      }
    }
    result.figures.push_back(fig);
    say("fig6_cart_table" + (fig.error.empty() ? "" : ": " + fig.error));
  }
  // Figs 11, 12: the paper's sideways push, its time from the baseline walk's first step.
  std::vector<PushPhase> phases;
  std::string phase_error = undisturbed[0].error;
  if (undisturbed[0].completed) {
    PhaseOptions o;
    o.paper_delay_s = c.push_after_first_step_s;
    phases = find_push_phases(undisturbed[0].controller, o, phase_error);
  }
  double push_time = NAN;
  for (const auto& p : phases)
    if (p.name == "paper") {
      const auto& tr = undisturbed[0].controller.col("t_run");
      push_time = p.controller_time + (tr[1] - tr[0]);  // in simulated time
    }
  PairRunResult pushed[2];
  if (std::isfinite(push_time)) {
    ScenarioPush push{push_time, c.push_duration_s, push_direction(c.push_direction), c.push_point_m};
    for (double& f : push.force_n) f *= c.push_impulse_Ns / c.push_duration_s;
    std::thread other([&] { pushed[1] = walk("push-" + modes[1], modes[1], {push}); });
    pushed[0] = walk("push-" + modes[0], modes[0], {push});
    other.join();
  }
  for (int m = 0; m < 2; ++m) {
    const std::string name = m == 0 ? "fig11_push_" + modes[0] : "fig12_push_" + modes[1];
    const std::string title = std::string(m == 0 ? "Fig. 11: " : "Fig. 12: ") + "--balance " + modes[m] + ", " + what +
                              "\npush " + c.push_direction + " " + fmt(c.push_impulse_Ns) + " N s (" + fmt(c.push_duration_s) +
                              " s) at t = " + fmt(push_time) + " s, " + fmt(c.push_after_first_step_s) +
                              " s after the first step" + (pushed[m].completed && fell(pushed[m].truth) ? " - FELL" : "");
    PaperFigure fig{name, c.out_dir / (name + ".png"), c.out_dir / (name + ".csv"), title,
                    std::isfinite(push_time) ? pushed[m].error : "no push time: " + phase_error};
    if (pushed[m].completed) fig = walking_figure(c, name, title, pushed[m]);
    result.figures.push_back(fig);
    say(name + (fig.error.empty() ? "" : ": " + fig.error));
  }
  return result;
}

}  // namespace darwin::experiment
