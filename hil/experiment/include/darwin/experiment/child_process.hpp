#pragma once
// A child program with its stdout / stderr in files: spawned without a shell, waited for with a
// deadline, killed (SIGKILL) if still running when the object goes.
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace darwin::experiment {

class ChildProcess {
 public:
  // Spawns `exe args...` with stdout / stderr into dir/<tag>.out and dir/<tag>.err. `ok()` is false
  // (and `error()` says why) if it could not be started.
  ChildProcess(const std::string& exe, const std::vector<std::string>& args, const std::filesystem::path& dir,
               const std::string& tag);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool ok() const { return pid_ > 0; }
  const std::string& error() const { return error_; }
  bool running();
  // Exit status, 128 + signal if killed by one, or -1 if it did not end within `timeout`.
  int wait(std::chrono::milliseconds timeout);
  void signal(int sig);
  std::string stdout_text() const;
  std::string stderr_text() const;

 private:
  int status_code() const;
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = 0;
  std::string error_;
  std::filesystem::path out_path_, err_path_;
};

}  // namespace darwin::experiment
