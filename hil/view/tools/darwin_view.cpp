// darwin-view: a browser view of a run, replayed from darwin-sim's ground-truth log (and darwin-walk's log)
// or followed live while darwin-sim writes it. hil/view/README.md.
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "darwin/view/view_server.hpp"

#ifndef DARWIN_VIEW_WEB_DIR
#define DARWIN_VIEW_WEB_DIR ""
#endif
#ifndef DARWIN_ASSETS_DIR
#define DARWIN_ASSETS_DIR ""
#endif

namespace {

constexpr const char* kUsage =
    "usage: darwin-view [--live] TRUTH.csv [WALK.csv] [--port N] [--host ADDR] [--walk-offset S]\n"
    "                   [--live-interval-ms MS] [--assets DIR] [--web DIR]\n"
    "\n"
    "  TRUTH.csv              darwin-sim's ground-truth log (--plant ode --log TRUTH.csv)\n"
    "  WALK.csv               darwin-walk's log of the same run (--log WALK.csv): plan, ZMP reference\n"
    "  --live                 follow the files while they are written (rows streamed as they come)\n"
    "  --port N               HTTP port (default 8080; 0 = any free port, printed)\n"
    "  --host ADDR            address to listen on (default 127.0.0.1)\n"
    "  --walk-offset S        ground-truth t = darwin-walk t_run + S (default 0.01 s, the lockstep pairing;\n"
    "                         live: estimated from the rows' arrival)\n"
    "  --live-interval-ms MS  live: read the files and send new rows every MS ms (default 16)\n"
    "  --assets DIR           where darwin-op.urdf is (default: the source tree's assets/)\n"
    "  --web DIR              the built page (default: the build tree's hil/view/web/dist)\n";

int bad(const std::string& what) {
  std::fprintf(stderr, "darwin-view: error: %s (darwin-view --help)\n", what.c_str());
  return 2;
}

bool number(std::string_view s, double& v) {
  std::string text(s);
  char* end = nullptr;
  errno = 0;
  v = std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size() && errno == 0;
}

}  // namespace

int main(int argc, char** argv) {
  darwin::view::ViewOptions o;
  o.web_dir = DARWIN_VIEW_WEB_DIR;
  o.assets_dir = DARWIN_ASSETS_DIR;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    std::string v;
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--live") {
      o.live = true;
    } else if (a == "--port") {
      double p;
      if (!value(v) || !number(v, p) || p < 0 || p > 65535 || p != static_cast<int>(p)) return bad("--port needs a port number 0..65535");
      o.port = static_cast<unsigned short>(p);
    } else if (a == "--host") {
      if (!value(o.host)) return bad("--host needs an address");
    } else if (a == "--walk-offset") {
      double s;
      if (!value(v) || !number(v, s)) return bad("--walk-offset needs seconds");
      o.walk_offset_s = s;
    } else if (a == "--live-interval-ms") {
      double ms;
      if (!value(v) || !number(v, ms) || ms < 1 || ms > 1000) return bad("--live-interval-ms needs 1..1000");
      o.live_interval_ms = static_cast<int>(ms);
    } else if (a == "--assets") {
      if (!value(o.assets_dir)) return bad("--assets needs a directory");
    } else if (a == "--web") {
      if (!value(o.web_dir)) return bad("--web needs a directory");
    } else if (a.size() > 1 && a[0] == '-') {
      return bad("unknown option " + std::string(a));
    } else {
      files.emplace_back(a);
    }
  }
  if (files.empty()) return bad("no log given: darwin-view [--live] TRUTH.csv [WALK.csv]");
  if (files.size() > 2) return bad("at most two logs: the ground truth, then darwin-walk's");
  o.truth_path = files[0];
  if (files.size() == 2) o.walk_path = files[1];
  return darwin::view::run_view(o);
}
