#pragma once
// Waiting for a run to get somewhere, read from the CSV log it writes (darwin-sim's ground truth,
// darwin-walk's log; both flush every row), instead of a fixed sleep that measures the machine's load.
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

namespace darwin::closed_loop_test {

// Waits (polling, up to `limit`) until the CSV file at `path`, as far as it is written, has more than
// `min_rows` whole rows and, if `column` is given, a last whole row whose `column` exceeds `above`.
// A fixed sleep instead would measure the machine's load, not the program.
inline bool wait_for_rows(const std::filesystem::path& path, std::size_t min_rows, std::chrono::seconds limit,
                   const std::string& column = "", double above = 0) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < until) {
    std::ifstream in(path);
    std::string header, line, last_whole;
    std::size_t rows = 0;
    if (std::getline(in, header)) {
      while (std::getline(in, line))
        if (!in.eof()) last_whole = line, ++rows;  // the line at EOF may be half written
    }
    bool ok = rows > min_rows;
    if (ok && !column.empty()) {
      std::size_t index = 0, start = 0;
      bool found = false;
      for (std::size_t i = 0; i <= header.size(); ++i)
        if (i == header.size() || header[i] == ',') {
          if (header.substr(start, i - start) == column) { found = true; break; }
          ++index, start = i + 1;
        }
      ok = false;
      if (found) {
        std::size_t field = 0, from = 0;
        for (std::size_t i = 0; i <= last_whole.size() && !ok; ++i)
          if (i == last_whole.size() || last_whole[i] == ',') {
            if (field == index) ok = std::strtod(last_whole.c_str() + from, nullptr) > above;
            ++field, from = i + 1;
          }
      }
    }
    if (ok) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

}  // namespace darwin::closed_loop_test
