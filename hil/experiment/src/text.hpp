#pragma once
// Small text helpers shared by the experiment sources (private to the library).
#include <cstdio>
#include <string>

namespace darwin::experiment::text {

inline std::string fmt(double v, const char* format = "%.6g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// A program's message is its first line (the rest of stderr is detail).
inline std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

}  // namespace darwin::experiment::text
