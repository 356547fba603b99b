#include "csv_log.hpp"

#include <cerrno>
#include <charconv>
#include <cstring>

namespace darwin::controller::app {

bool CsvLog::open(const std::string& path, const std::vector<std::string>& columns, std::string& error) {
  close();
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) {
    error = "cannot open log file '" + path + "': " + std::strerror(errno);
    return false;
  }
  path_ = path;
  columns_ = columns.size();
  std::string header;
  for (std::size_t i = 0; i < columns.size(); ++i) header += (i ? "," : "") + columns[i];
  header += '\n';
  if (std::fputs(header.c_str(), file_) < 0 || std::fflush(file_) != 0) {
    error = "cannot write log file '" + path + "': " + std::strerror(errno);
    close();
    return false;
  }
  line_.reserve(columns_ * 16);
  return true;
}

bool CsvLog::row(std::span<const double> values) {
  if (!file_ || !error_.empty()) return false;
  if (values.size() != columns_) {
    error_ = "internal: log row has " + std::to_string(values.size()) + " values for " + std::to_string(columns_) + " columns";
    return false;
  }
  line_.clear();
  char buf[32];
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) line_ += ',';
    const auto r = std::to_chars(buf, buf + sizeof buf, values[i], std::chars_format::general, 9);
    line_.append(buf, r.ptr);
  }
  line_ += '\n';
  if (std::fwrite(line_.data(), 1, line_.size(), file_) != line_.size() || std::fflush(file_) != 0) {
    error_ = "writing log file '" + path_ + "' failed: " + std::strerror(errno);
    return false;
  }
  return true;
}

void CsvLog::close() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
}

}  // namespace darwin::controller::app
