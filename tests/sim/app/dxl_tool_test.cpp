// The hil `dxl` bench tool against darwin-sim: what a person at the bench sees.
#include <gtest/gtest.h>

#include <regex>
#include <set>

#include "sim_process.hpp"

namespace darwin::sim::apptest {
namespace {

// Runs dxl with args; returns (exit status, stdout).
std::pair<int, std::string> dxl(const SimProcess& sim, std::vector<std::string> args) {
  std::vector<std::string> all{"-p", sim.link()};
  all.insert(all.end(), args.begin(), args.end());
  static int n = 0;
  Process p(DXL_EXE, all, sim.dir(), "dxl" + std::to_string(n++));
  const int code = p.wait(60s);
  return {code, p.stdout_text()};
}

std::set<int> scan(const SimProcess& sim) {
  const auto [code, out] = dxl(sim, {"scan"});
  EXPECT_EQ(code, 0) << out;
  std::set<int> ids;
  const std::regex line(R"(ID\s+(\d+):)");
  for (auto it = std::sregex_iterator(out.begin(), out.end(), line); it != std::sregex_iterator(); ++it)
    ids.insert(std::stoi((*it)[1]));
  return ids;
}

std::set<int> servos_and(std::initializer_list<int> extra) {
  std::set<int> s(extra);
  for (int id = 1; id <= 20; ++id) s.insert(id);
  return s;
}

TEST(DxlTool, ScanFindsCm730ThenTheServosAfterPowerOn) {
  if (std::string(DXL_EXE).empty()) GTEST_SKIP() << "hil's dxl tool is not part of this build";
  SimProcess sim;
  EXPECT_EQ(scan(sim), std::set<int>({200}));
  EXPECT_EQ(dxl(sim, {"power", "on"}).first, 0);
  EXPECT_EQ(scan(sim), servos_and({200}));
  EXPECT_EQ(dxl(sim, {"power", "off"}).first, 0);
  EXPECT_EQ(scan(sim), std::set<int>({200}));
}

TEST(DxlTool, ScanWithFsrBoards) {
  if (std::string(DXL_EXE).empty()) GTEST_SKIP() << "hil's dxl tool is not part of this build";
  SimProcess sim({"--fsr"});
  EXPECT_EQ(scan(sim), std::set<int>({200}));
  EXPECT_EQ(dxl(sim, {"power", "on"}).first, 0);
  EXPECT_EQ(scan(sim), servos_and({111, 112, 200}));
}

}  // namespace
}  // namespace darwin::sim::apptest
