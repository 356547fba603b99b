#pragma once
// Test helper: run a program with a deadline and capture stdout / stderr.
#include <chrono>
#include <string>
#include <vector>

namespace darwin::hil::test {

struct ProcessResult {
  int exit_code = -1;   // -1 if killed by a signal
  int signal = 0;       // terminating signal, 0 if exited
  bool timed_out = false;
  std::string out, err;
};

// Runs argv[0] with the arguments. If `interrupt_after` is positive, SIGINT is sent after that long.
// The child is killed (SIGKILL) when `timeout` passes.
ProcessResult run_process(const std::vector<std::string>& argv,
                          std::chrono::milliseconds timeout = std::chrono::milliseconds(20000),
                          std::chrono::milliseconds interrupt_after = std::chrono::milliseconds(0));

// Number of '\n'-terminated lines (a trailing unterminated fragment counts as one).
int line_count(const std::string& text);

}  // namespace darwin::hil::test

namespace darwin::hil::test {

// A program running in the background (dxl tap), stdout / stderr into files under `dir`.
class BackgroundProcess {
 public:
  BackgroundProcess(const std::vector<std::string>& argv, const std::string& dir, const std::string& tag);
  ~BackgroundProcess();  // SIGKILL if still running
  BackgroundProcess(const BackgroundProcess&) = delete;
  BackgroundProcess& operator=(const BackgroundProcess&) = delete;

  bool started() const { return pid_ > 0; }
  bool running();
  void signal(int sig);
  // Waits for the exit (SIGKILL after `timeout`, then timed_out is set) and collects the output.
  ProcessResult wait(std::chrono::milliseconds timeout = std::chrono::milliseconds(20000));

 private:
  int pid_ = -1;
  bool exited_ = false;
  int status_ = 0;
  std::string out_path_, err_path_;
};

}  // namespace darwin::hil::test
