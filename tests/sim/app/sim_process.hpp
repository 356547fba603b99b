#pragma once
// Test harness: runs the real darwin-sim executable on a pty in a temporary directory, and a raw
// client port for byte-exact checks (the hil BusMaster is used where it can express the case).
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "darwin/protocols/packet.hpp"

extern char** environ;

namespace darwin::sim::apptest {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

inline protocols::Bytes H(const std::string& hex) {
  protocols::Bytes out;
  std::istringstream in(hex);
  std::string b;
  while (in >> b) out.push_back(static_cast<std::uint8_t>(std::stoul(b, nullptr, 16)));
  return out;
}

inline std::filesystem::path make_temp_dir() {
  std::string tmpl = (std::filesystem::temp_directory_path() / "darwin-sim-test-XXXXXX").string();
  if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
  return tmpl;
}

// Spawns `exe args...` with stdout/stderr into files. Does not wait.
class Process {
 public:
  Process(const std::string& exe, const std::vector<std::string>& args, const std::filesystem::path& dir,
          const std::string& tag = "proc") {
    out_path_ = dir / (tag + ".out");
    err_path_ = dir / (tag + ".err");
    std::vector<std::string> all{exe};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, exe.c_str(), &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
    if (pid_ < 0) throw std::runtime_error("cannot spawn " + exe);
  }
  ~Process() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      int st;
      ::waitpid(pid_, &st, 0);
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  bool running() {
    if (exited_) return false;
    int st = 0;
    const pid_t r = ::waitpid(pid_, &st, WNOHANG);
    if (r == pid_) {
      exited_ = true;
      status_ = st;
    }
    return !exited_;
  }
  // Waits for exit; returns the exit status (or 128 + signal), -1 on timeout.
  int wait(std::chrono::milliseconds timeout = 10s) {
    const auto end = Clock::now() + timeout;
    while (running()) {
      if (Clock::now() > end) return -1;
      std::this_thread::sleep_for(2ms);
    }
    if (WIFEXITED(status_)) return WEXITSTATUS(status_);
    if (WIFSIGNALED(status_)) return 128 + WTERMSIG(status_);
    return -2;
  }
  // Blocks in waitpid until exit (no polling granularity: for timing a run); returns as wait() does.
  int wait_blocking() {
    if (!exited_) {
      while (::waitpid(pid_, &status_, 0) < 0 && errno == EINTR) {
      }
      exited_ = true;
    }
    if (WIFEXITED(status_)) return WEXITSTATUS(status_);
    if (WIFSIGNALED(status_)) return 128 + WTERMSIG(status_);
    return -2;
  }
  void signal(int sig) { ::kill(pid_, sig); }
  std::string stderr_text() const { return slurp(err_path_); }
  std::string stdout_text() const { return slurp(out_path_); }

 private:
  static std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = 0;
  std::filesystem::path out_path_, err_path_;
};

// darwin-sim on a pty in its own temp dir; the constructor waits until the symlink exists.
class SimProcess {
 public:
  explicit SimProcess(std::vector<std::string> extra = {}, bool ideal_lockstep = true)
      : dir_(make_temp_dir()), link_(dir_ / "darwin") {
    std::vector<std::string> args{"--pty", link_.string()};
    if (ideal_lockstep) args.insert(args.end(), {"--plant", "ideal", "--clock", "lockstep"});
    args.insert(args.end(), extra.begin(), extra.end());
    proc_ = std::make_unique<Process>(DARWIN_SIM_EXE, args, dir_, "darwin-sim");
    const auto end = Clock::now() + 10s;
    std::error_code ec;
    while (!std::filesystem::is_symlink(link_, ec)) {
      if (!proc_->running() || Clock::now() > end)
        throw std::runtime_error("darwin-sim did not create " + link_.string() + ": " + proc_->stderr_text());
      std::this_thread::sleep_for(2ms);
    }
  }
  ~SimProcess() {
    if (proc_->running()) {
      proc_->signal(SIGTERM);
      proc_->wait(5s);
    }
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  const std::filesystem::path& dir() const { return dir_; }
  std::string link() const { return link_.string(); }
  Process& process() { return *proc_; }

 private:
  std::filesystem::path dir_, link_;
  std::unique_ptr<Process> proc_;
};

// A raw client on the pty slave: exact bytes in and out.
class RawPort {
 public:
  explicit RawPort(const std::string& path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd_ < 0) throw std::runtime_error("cannot open " + path);
    termios t{};
    ::tcgetattr(fd_, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(fd_, TCSANOW, &t);
  }
  ~RawPort() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawPort(const RawPort&) = delete;
  RawPort& operator=(const RawPort&) = delete;
  int fd() const { return fd_; }

  void write(const protocols::Bytes& b) {
    std::size_t off = 0;
    while (off < b.size()) {
      const ssize_t n = ::write(fd_, b.data() + off, b.size() - off);
      if (n > 0) {
        off += static_cast<std::size_t>(n);
      } else if (n < 0 && errno == EAGAIN) {
        pollfd p{fd_, POLLOUT, 0};
        ::poll(&p, 1, 100);
      } else {
        throw std::runtime_error("write to pty failed");
      }
    }
  }
  void write_hex(const std::string& hex) { write(H(hex)); }
  // Reads until `n` bytes arrived or `timeout` passed.
  protocols::Bytes read_n(std::size_t n, std::chrono::milliseconds timeout = 3s) {
    protocols::Bytes out;
    const auto end = Clock::now() + timeout;
    while (out.size() < n) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()).count();
      if (left <= 0) break;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left)) <= 0) continue;
      std::uint8_t buf[1024];
      const ssize_t r = ::read(fd_, buf, std::min(sizeof buf, n - out.size()));
      if (r > 0) out.insert(out.end(), buf, buf + r);
    }
    return out;
  }
  // Reads whatever arrives until the line has been quiet for `quiet`.
  protocols::Bytes read_quiet(std::chrono::milliseconds quiet = 150ms) {
    protocols::Bytes out;
    for (;;) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(quiet.count())) <= 0) return out;
      std::uint8_t buf[1024];
      const ssize_t r = ::read(fd_, buf, sizeof buf);
      if (r > 0) out.insert(out.end(), buf, buf + r);
      else return out;
    }
  }
  void discard_input() {
    ::tcflush(fd_, TCIFLUSH);
    std::uint8_t buf[1024];
    while (::read(fd_, buf, sizeof buf) > 0) {
    }
  }
  // Sends `hex`, returns the `expect` bytes that come back as hex ("" if nothing within the timeout).
  std::string ask(const std::string& hex, std::size_t expect, std::chrono::milliseconds timeout = 3s) {
    discard_input();
    write_hex(hex);
    return protocols::to_hex(read_n(expect, timeout));
  }
  // Sends `hex` and checks that nothing comes back within `quiet`.
  std::string ask_silent(const std::string& hex, std::chrono::milliseconds quiet = 150ms) {
    discard_input();
    write_hex(hex);
    return protocols::to_hex(read_quiet(quiet));
  }

 private:
  int fd_ = -1;
};

}  // namespace darwin::sim::apptest
