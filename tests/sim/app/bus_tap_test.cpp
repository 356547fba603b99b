// Acceptance of issue 11 item 4 (bus tap, decode, replay) with the real executables over real ptys:
// darwin-walk walks darwin-sim's ODE robot in lockstep through `dxl tap`; the recording decodes to the
// expected instruction mix and replays against a fresh darwin-sim with the same options without a
// single differing byte, while a changed sim option makes the replay report differences.
#include <gtest/gtest.h>

#include <map>
#include <regex>

#include "sim_process.hpp"

namespace darwin::sim::apptest {
namespace {

// The recorded robot: lockstep, FSR feet (so darwin-walk's PINGs of 111/112 are answered, no
// timeouts), and ADC noise, so that a different --seed shows in the replies.
std::vector<std::string> sim_options(const std::string& seed = "7") {
  return {"--plant", "ode", "--clock", "lockstep", "--fsr", "--adc-noise", "3", "--seed", seed};
}

bool contains(const std::string& hay, const std::string& needle) { return hay.find(needle) != std::string::npos; }

struct ToolRun {
  int code = -1;
  std::string out, err;
};

ToolRun dxl(const std::filesystem::path& dir, std::vector<std::string> args) {
  static int n = 0;
  Process p(DXL_EXE, args, dir, "dxl" + std::to_string(n++));
  ToolRun r;
  r.code = p.wait(60s);
  r.out = p.stdout_text();
  r.err = p.stderr_text();
  return r;
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// One darwin-walk session recorded through dxl tap, made once per test process.
struct Recorded {
  ~Recorded() {
    std::error_code ec;
    if (!dir.empty()) std::filesystem::remove_all(dir, ec);
  }
  std::filesystem::path dir, file;
  int walk_code = -1, tap_code = -1;
  std::string walk_err, tap_out, tap_err;
};

const Recorded& recorded_walk() {
  static const Recorded rec = [] {
    Recorded r;
    r.dir = make_temp_dir();
    r.file = r.dir / "walk.tap";
    SimProcess sim(sim_options(), /*ideal_lockstep=*/false);
    const auto tap_link = r.dir / "tap";
    Process tap(DXL_EXE, {"--port", sim.link(), "tap", "--pty", tap_link.string(), "--out", r.file.string()}, r.dir, "tap");
    const auto end = Clock::now() + 10s;
    std::error_code ec;
    while (!std::filesystem::is_symlink(tap_link, ec) && tap.running() && Clock::now() < end) std::this_thread::sleep_for(2ms);
    // As the closed-loop tests run it: a long reply deadline keeps a loaded machine from turning a late
    // reply into a retry (which a faster replay would then see as a difference).
    Process walk(DARWIN_WALK_EXE, {"--port", tap_link.string(), "--clock", "lockstep", "--walk", "0.1,0,0@3",
                                   "--timeout-margin-ms", "200"},
                 r.dir, "darwin-walk");
    r.walk_code = walk.wait(120s);
    r.walk_err = walk.stderr_text();
    r.tap_code = tap.wait(10s);  // ends by itself when darwin-walk closes the pty
    r.tap_out = tap.stdout_text();
    r.tap_err = tap.stderr_text();
    return r;
  }();
  return rec;
}

// A fresh darwin-sim with the recorded options but `seed`, plus `extra`, replayed against.
ToolRun replay_against(std::vector<std::string> extra, const std::string& seed = "7") {
  const Recorded& rec = recorded_walk();
  std::vector<std::string> options = sim_options(seed);
  options.insert(options.end(), extra.begin(), extra.end());
  SimProcess sim(options, /*ideal_lockstep=*/false);
  return dxl(sim.dir(), {"--port", sim.link(), "replay", rec.file.string()});
}

#define REQUIRE_TOOLS()                                                                        \
  do {                                                                                         \
    if (std::string(DXL_EXE).empty() || std::string(DARWIN_WALK_EXE).empty())                  \
      GTEST_SKIP() << "needs dxl and darwin-walk in the build";                                \
    if (!kHaveOde) GTEST_SKIP() << "needs the ODE plant";                                      \
  } while (0)

#ifdef DARWIN_SIM_TEST_HAVE_ODE
constexpr bool kHaveOde = true;
#else
constexpr bool kHaveOde = false;
#endif

TEST(BusTap, WalkRecordedThroughTheTapDecodesToTheExpectedInstructionMix) {
  REQUIRE_TOOLS();
  const Recorded& rec = recorded_walk();
  ASSERT_EQ(rec.walk_code, 0) << rec.walk_err;
  ASSERT_EQ(rec.tap_code, 0) << rec.tap_err;
  EXPECT_TRUE(contains(rec.tap_err, "dxl tap: host hung up")) << rec.tap_err;
  EXPECT_TRUE(contains(rec.tap_out, "host -> robot: ")) << rec.tap_out;
  EXPECT_FALSE(contains(rec.tap_out, "not packets")) << rec.tap_out;

  const ToolRun d = dxl(rec.dir, {"decode", rec.file.string()});
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_TRUE(d.err.empty()) << d.err;
  std::smatch m;
  const std::regex mix(R"(# host> (.*); robot< STATUS (\d+); not packets: 0\n)");
  ASSERT_TRUE(std::regex_search(d.out, m, mix)) << d.out.substr(d.out.size() - std::min<std::size_t>(d.out.size(), 500));
  std::map<std::string, int> count;
  const std::string list = m[1];
  const std::regex item(R"(([A-Z_]+) (\d+))");
  for (auto it = std::sregex_iterator(list.begin(), list.end(), item); it != std::sregex_iterator(); ++it)
    count[(*it)[1]] = std::stoi((*it)[2]);
  std::printf("[bus tap] recorded: %s; STATUS %s\n", list.c_str(), m[2].str().c_str());
  for (const char* instruction : {"PING", "READ", "WRITE", "SYNC_WRITE", "BULK_READ"})
    EXPECT_GT(count[instruction], 0) << instruction << " missing from: " << list;
  EXPECT_GT(count["BULK_READ"], 300) << "one per 10 ms period of a 3 s walk and its start and stop";
  EXPECT_EQ(count["SYNC_WRITE"], count["BULK_READ"]) << "each period writes the goals, then reads";
  // Every packet line: number, time, direction, decoded packet.
  const std::regex packet_line(R"(^ *\d+ +\d+\.\d{6} (host> |robot<) (PING|READ|WRITE|SYNC_WRITE|BULK_READ|STATUS) .*$)");
  std::istringstream in(d.out);
  std::string line;
  int packets = 0;
  while (std::getline(in, line)) {
    if (line.rfind("# ", 0) == 0) continue;
    EXPECT_TRUE(std::regex_match(line, packet_line)) << line;
    ++packets;
  }
  EXPECT_GT(packets, 10000);
  EXPECT_TRUE(contains(d.out, "STATUS id 111 ok") && contains(d.out, "STATUS id 112 ok")) << "FSR feet answered";
}

TEST(BusTap, ReplayAgainstAFreshSimWithTheSameOptionsHasNoDifferences) {
  REQUIRE_TOOLS();
  ASSERT_EQ(recorded_walk().walk_code, 0) << recorded_walk().walk_err;
  const ToolRun r = replay_against({});
  EXPECT_EQ(r.code, 0) << r.out.substr(0, 2000) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(\d+ replies compared: 0 differ, 0 missing, 0 extra, 0 with bytes)"))) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out.substr(0, 2000);
}

TEST(BusTap, ReplayWithAnotherGyroScaleReportsTheGyroBytes) {
  REQUIRE_TOOLS();
  ASSERT_EQ(recorded_walk().walk_code, 0) << recorded_walk().walk_err;
  const ToolRun r = replay_against({"--gyro-scale", "webots"});
  EXPECT_EQ(r.code, 1) << r.out.substr(0, 2000);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_TRUE(contains(r.err, "replies differ from the recording")) << r.err;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(#\d+ STATUS id 200 \(reply to #\d+ BULK_READ\): \d+ of \d+ bytes differ: @\d+ \[GYRO_[XYZ]\] expected 0x[0-9A-F]{2} got 0x[0-9A-F]{2})")))
      << r.out.substr(0, 2000);
  EXPECT_FALSE(std::regex_search(r.out, std::regex(R"(STATUS id ([1-9]|1[0-9]|20) \()"))) << "the servos answer as recorded";
  EXPECT_TRUE(contains(r.out, " 0 missing, 0 extra")) << r.out.substr(r.out.size() - std::min<std::size_t>(r.out.size(), 400));
}

TEST(BusTap, ReplayWithAnotherSeedReportsDifferences) {
  REQUIRE_TOOLS();
  ASSERT_EQ(recorded_walk().walk_code, 0) << recorded_walk().walk_err;
  const ToolRun r = replay_against({}, "8");
  EXPECT_EQ(r.code, 1) << r.out.substr(0, 2000);
  EXPECT_TRUE(contains(r.out, "[LEFT_MIC")) << "the ADC noise: " << r.out.substr(0, 2000);
  EXPECT_TRUE(contains(r.err, "replies differ from the recording")) << r.err;
}

TEST(BusTap, DamagedRecordingIsOneErrorLineFromDecodeAndReplay) {
  REQUIRE_TOOLS();
  const Recorded& rec = recorded_walk();
  ASSERT_EQ(rec.tap_code, 0) << rec.tap_err;
  std::ifstream in(rec.file, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string whole = ss.str();
  const auto cut = rec.dir / "cut.tap";
  std::ofstream(cut, std::ios::binary) << whole.substr(0, whole.size() / 2);  // mid-record, like a copy cut short
  const ToolRun d = dxl(rec.dir, {"decode", cut.string()});
  EXPECT_EQ(d.code, 2);
  EXPECT_EQ(lines(d.err), 1) << d.err;
  EXPECT_TRUE(contains(d.err, "dxl: error: " + cut.string() + ":")) << d.err;
  EXPECT_TRUE(contains(d.err, "cut off")) << d.err;
  SimProcess sim(sim_options(), /*ideal_lockstep=*/false);
  const ToolRun r = dxl(sim.dir(), {"--port", sim.link(), "replay", cut.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_TRUE(contains(r.err, "nothing was replayed")) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

}  // namespace
}  // namespace darwin::sim::apptest
