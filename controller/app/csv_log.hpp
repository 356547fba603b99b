#pragma once
// A CSV log flushed after every row, so a run stopped hard (SIGKILL aside) loses nothing and a
// reader never sees half a row. Write errors (disk full, removed file system) are reported once and
// latch: the owner decides whether to stop.
#include <cstdio>
#include <span>
#include <string>
#include <vector>

namespace darwin::controller::app {

class CsvLog {
 public:
  CsvLog() = default;
  CsvLog(const CsvLog&) = delete;
  CsvLog& operator=(const CsvLog&) = delete;
  ~CsvLog() { close(); }

  // Opens (truncates) `path` and writes the header. Returns false with `error` set on failure.
  bool open(const std::string& path, const std::vector<std::string>& columns, std::string& error);
  // Writes one row (values.size() must equal the column count). Returns false once a write failed.
  bool row(std::span<const double> values);
  bool is_open() const { return file_ != nullptr; }
  const std::string& error() const { return error_; }
  void close();

 private:
  std::FILE* file_ = nullptr;
  std::size_t columns_ = 0;
  std::string path_, error_;
  std::string line_;
};

}  // namespace darwin::controller::app
