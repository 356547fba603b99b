#include "darwin/hil/byte_link.hpp"

namespace darwin::hil {

const char* to_string(LinkStatus status) {
  switch (status) {
    case LinkStatus::Ok: return "ok";
    case LinkStatus::NoSuchPort: return "no such port";
    case LinkStatus::PermissionDenied: return "permission denied";
    case LinkStatus::NotATty: return "not a tty";
    case LinkStatus::Busy: return "port busy";
    case LinkStatus::ConfigFailed: return "line set-up failed";
    case LinkStatus::WriteTimeout: return "write timeout";
    case LinkStatus::Disconnected: return "device vanished";
    case LinkStatus::IoError: return "I/O error";
    case LinkStatus::Closed: return "link closed";
  }
  return "?";
}

}  // namespace darwin::hil
