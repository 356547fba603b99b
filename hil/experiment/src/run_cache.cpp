#include "darwin/experiment/run_cache.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

namespace darwin::experiment {

std::string hash_hex(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string file_fingerprint(const std::filesystem::path& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return "missing";
  const auto time = std::filesystem::last_write_time(path, ec).time_since_epoch().count();
  return std::to_string(size) + "@" + std::to_string(time);
}

std::string content_fingerprint(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "missing";
  std::stringstream ss;
  ss << in.rdbuf();
  return hash_hex(ss.str());
}

bool write_file_whole(const std::filesystem::path& path, const std::string& text) {
  const auto tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out.flush()) return false;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  return !ec;
}

RunCache::RunCache(std::filesystem::path dir) : dir_(std::move(dir)) {}

std::filesystem::path RunCache::path_of(const std::string& key) const { return dir_ / (hash_hex(key) + ".run"); }

std::optional<RunValues> RunCache::get(const std::string& key) const {
  if (dir_.empty()) return std::nullopt;
  std::ifstream in(path_of(key));
  std::string line;
  // The key is stored in full: a hash collision, or an older format, is a miss.
  if (!std::getline(in, line) || line != "key=" + key) return std::nullopt;
  RunValues values;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) values[line.substr(0, eq)] = line.substr(eq + 1);
  }
  if (values["complete"] != "1") return std::nullopt;
  return values;
}

bool RunCache::put(const std::string& key, const RunValues& values, std::string& error) const {
  if (dir_.empty()) return true;
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  const auto final_path = path_of(key);
  const auto tmp = final_path.string() + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp);
    out << "key=" << key << '\n';
    for (const auto& [k, v] : values) out << k << '=' << v << '\n';
    out << "complete=1\n";
    out.flush();
    if (!out) {
      error = "cannot write " + tmp;
      return false;
    }
  }
  std::filesystem::rename(tmp, final_path, ec);
  if (ec) {
    error = "cannot rename " + tmp + ": " + ec.message();
    return false;
  }
  return true;
}

}  // namespace darwin::experiment
