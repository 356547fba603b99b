#pragma once
// Results of deterministic runs, kept by the parameters that decide them: an interrupted sweep resumes
// where it stopped and an unchanged cell is not rerun. One small file per run, written atomically
// (temporary file, then rename), so a sweep killed mid-write leaves no half result behind.
#include <filesystem>
#include <map>
#include <optional>
#include <string>

namespace darwin::experiment {

using RunValues = std::map<std::string, std::string>;

class RunCache {
 public:
  // An empty `dir` disables the cache (every get misses, every put succeeds without storing).
  explicit RunCache(std::filesystem::path dir);
  // `key`: every parameter that decides the run, as one line of text.
  std::optional<RunValues> get(const std::string& key) const;
  bool put(const std::string& key, const RunValues& values, std::string& error) const;
  std::filesystem::path path_of(const std::string& key) const;

 private:
  std::filesystem::path dir_;
};

// Identifies a file's version for a cache key: its size and modification time, or "missing".
std::string file_fingerprint(const std::filesystem::path& path);
// Its whole content, hashed (for configs and scenarios, whose edits must invalidate the cache).
std::string content_fingerprint(const std::filesystem::path& path);
// Writes `text` to path.tmp, then renames it to `path`: a reader never sees half a file. False if
// either step fails (the old file, if any, is then left as it was).
bool write_file_whole(const std::filesystem::path& path, const std::string& text);

// FNV-1a, 64 bit, as 16 hex digits: stable across runs and builds (unlike std::hash).
std::string hash_hex(const std::string& text);

}  // namespace darwin::experiment
