// hil/yaml_config: every problem is one line, also when the offending key or value itself holds line
// breaks or other control characters (they are escaped). Found by tests/controller/fuzz and
// tests/sim/fuzz (fuzz_walk_config, fuzz_scenario).
#include <gtest/gtest.h>

#include <string>

#include "darwin/hil/yaml_config.hpp"

namespace darwin::hil::yaml {
namespace {

std::string error_of(const std::string& text, const auto& read) {
  try {
    const Reader r("f.yaml");
    read(r, parse(text, "f.yaml"));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(YamlConfig, KeysWithLineBreaksStayOnOneLine) {
  const auto keys = [](const Reader& r, const YAML::Node& root) { r.check_keys(root, "", {"a", "b"}); };
  EXPECT_EQ(error_of("\"x\\ny\\r\": 1\n", keys), "f.yaml:1:1: 'x\\ny\\r': unknown key (allowed: a, b)");
  EXPECT_EQ(error_of("? |\n  one\n  two\n: 1\n", keys), "f.yaml:1:3: 'one\\ntwo\\n': unknown key (allowed: a, b)");
  const auto section = [](const Reader& r, const YAML::Node& root) { r.section(root, "s", {{"a", nullptr}}); };
  EXPECT_EQ(error_of("\"tab\\there\\x01\": 1\n", section), "f.yaml:1:1: 's.tab\\there\\x01': unknown key (allowed: a)");
}

TEST(YamlConfig, ValuesWithLineBreaksStayOnOneLine) {
  const auto number = [](const Reader& r, const YAML::Node& root) { r.number(root["a"], "a"); };
  EXPECT_EQ(error_of("a: \"1\\n2\"\n", number), "f.yaml:1:4: 'a': expected a number, got '1\\n2'");
  const auto choice = [](const Reader& r, const YAML::Node& root) { r.choice(root["a"], "a", {"x", "y"}); };
  EXPECT_EQ(error_of("a: |\n  z\n", choice), "f.yaml:1:4: 'a': expected one of x, y, got 'z\\n'");
}

}  // namespace
}  // namespace darwin::hil::yaml
