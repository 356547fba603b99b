#pragma once
// Helpers shared by the libFuzzer targets of tests/<module>/fuzz (tests/fuzz/README.md).
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>

namespace darwin::fuzz {

// A broken invariant: says which, then aborts (libFuzzer saves the input as a crash).
[[noreturn]] inline void fail(const char* what, const char* file, int line) {
  std::fprintf(stderr, "fuzz invariant broken at %s:%d: %s\n", file, line, what);
  std::abort();
}
#define DARWIN_FUZZ_CHECK(cond) ((cond) ? (void)0 : ::darwin::fuzz::fail(#cond, __FILE__, __LINE__))

// An exception that left a loader whose contract is "succeed or return / throw its one error".
[[noreturn]] inline void escaped(const char* what) {
  std::fprintf(stderr, "fuzz: exception escaped the loader: %s\n", what);
  std::abort();
}

// A loader's error message: something a person can read, on one line.
inline bool one_line_message(std::string_view m) {
  return !m.empty() && m.find('\n') == std::string_view::npos && m.find('\r') == std::string_view::npos;
}

// For loaders that only read a path: the input goes into an in-memory file (memfd), read back
// through /proc/self/fd. No disk I/O; one file for the whole run, rewritten for each input.
class MemFile {
 public:
  explicit MemFile(const char* name) : fd_(memfd_create(name, MFD_CLOEXEC)) {
    if (fd_ < 0) {
      std::perror("memfd_create");
      std::abort();
    }
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  ~MemFile() { close(fd_); }
  MemFile(const MemFile&) = delete;
  MemFile& operator=(const MemFile&) = delete;

  const std::string& write(const std::uint8_t* data, std::size_t size) {
    if (ftruncate(fd_, 0) != 0) std::abort();
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = pwrite(fd_, data + done, size - done, static_cast<off_t>(done));
      if (n <= 0) std::abort();
      done += static_cast<std::size_t>(n);
    }
    return path_;
  }
  const std::string& path() const { return path_; }

 private:
  int fd_;
  std::string path_;
};

}  // namespace darwin::fuzz
