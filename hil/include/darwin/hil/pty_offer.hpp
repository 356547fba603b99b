#pragma once
// PtyOffer: a pseudo-tty offered to a client program as if it were a serial port. A posix_openpt master
// (raw, non-blocking) that we hold, and a symlink PATH -> its slave (/dev/pts/N) that the client opens.
// Used by darwin-sim --pty (serving the emulated bus) and dxl tap --pty (the host side of a tap).
//
// The master "hangs up" (polls POLLHUP, reads EIO) while no process has the slave open; the client may
// close and reopen PATH at any time. Nothing here throws: open() returns the reason in one line.
#include <memory>
#include <string>

#include "darwin/hil/byte_link.hpp"

namespace darwin::hil {

class PtyOffer {
 public:
  struct OpenResult {
    std::unique_ptr<PtyOffer> offer;  // null on failure
    LinkResult status;                // why it failed, one line naming `link_path`
  };
  // Creates the pty and the symlink. Refuses to replace anything at `link_path` except a stale pty
  // symlink: one into /dev/pts/ whose target no longer exists (left by a killed darwin-sim or dxl tap).
  static OpenResult open(const std::string& link_path);

  ~PtyOffer();
  PtyOffer(const PtyOffer&) = delete;
  PtyOffer& operator=(const PtyOffer&) = delete;

  int master_fd() const { return master_; }
  const std::string& slave_path() const { return slave_; }
  const std::string& link_path() const { return link_; }
  // Removes the symlink if it still points to our slave. Safe to call twice.
  void remove_link();
  // True while no process has the slave open.
  bool hung_up() const;
  // An inotify descriptor (non-blocking) that becomes readable when any process opens the slave, so a
  // server can wait for a client without polling; -1 if inotify is unavailable (then poll hung_up()).
  // Drain it with drain_open_events() before checking hung_up().
  int open_events_fd() const { return inotify_; }
  void drain_open_events() const;
  // Discards bytes written to the slave side that nobody read (called when a client leaves).
  void discard_unread_output();
  // The master as a ByteLink (nominal baud). While no client has the slave open, reads and writes
  // report Disconnected; that is not sticky: a client may come (back) at any time.
  ByteLink& link();

 private:
  class MasterLink;
  PtyOffer();
  std::string link_;
  std::string slave_;
  int master_ = -1;
  int inotify_ = -1;
  bool linked_ = false;
  std::unique_ptr<MasterLink> link_impl_;
};

}  // namespace darwin::hil
