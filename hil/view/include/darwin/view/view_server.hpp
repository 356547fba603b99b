#pragma once
// darwin-view's server: loads (replay) or tails (live) the ground-truth log and, optionally, darwin-walk's
// log, and serves the page (the bundle esbuild made, hil/view/web), the URDF and the rows over a
// WebSocket on one HTTP port (Boost.Beast, one thread). Protocol and data flow: hil/view/README.md.
#include <cstdint>
#include <optional>
#include <string>

namespace darwin::view {

struct ViewOptions {
  std::string truth_path;
  std::string walk_path;                 // empty: no controller log
  bool live = false;                     // tail the files while they are written
  std::string host = "127.0.0.1";
  unsigned short port = 8080;            // 0: any free port (the line "serving http://..." says which)
  std::string web_dir;                   // index.html, app.js, app.css
  std::string assets_dir;                // darwin-op.urdf
  std::optional<double> walk_offset_s;   // truth time = darwin-walk t_run + this; unset: see README
  int live_interval_ms = 16;             // live: how often the files are read and new rows sent (display rate)
};

// Runs until SIGINT / SIGTERM. Returns the exit status: 0, or 2 if an input problem was reported
// (the page showed it as well), 3 if the port could not be had, 1 on another run-time failure.
// Every line goes to stderr, prefixed "darwin-view: ".
int run_view(const ViewOptions& options);

}  // namespace darwin::view
