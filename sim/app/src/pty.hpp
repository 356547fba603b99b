#pragma once
// The pseudo-tty darwin-sim serves on: a posix_openpt master in raw mode, and a symlink PATH -> slave.
#include <string>

namespace darwin::sim::app {

class PtyEndpoint {
 public:
  // Creates the pty and the symlink. Refuses (std::runtime_error, one line) to replace anything at
  // `link_path` except a stale symlink of ours: a symlink into /dev/pts/ whose target no longer exists.
  explicit PtyEndpoint(std::string link_path);
  ~PtyEndpoint();
  PtyEndpoint(const PtyEndpoint&) = delete;
  PtyEndpoint& operator=(const PtyEndpoint&) = delete;

  int master_fd() const { return master_; }
  const std::string& slave_path() const { return slave_; }
  const std::string& link_path() const { return link_; }
  // Removes the symlink if it still points to our slave. Safe to call twice.
  void remove_link();
  // True while no process has the slave open (the master reads EIO / polls POLLHUP).
  bool hung_up() const;
  // Discards bytes written to the slave side that nobody read (called when a client leaves).
  void discard_unread_output();

 private:
  std::string link_;
  std::string slave_;
  int master_ = -1;
  bool linked_ = false;
};

}  // namespace darwin::sim::app
