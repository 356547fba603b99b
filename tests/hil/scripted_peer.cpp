#include "scripted_peer.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "darwin/protocols/stream_parser.hpp"

namespace darwin::hil::test {

namespace proto = darwin::protocols;

Bytes status_packet(std::uint8_t id, std::uint8_t error, std::span<const std::uint8_t> data) {
  Bytes out;
  proto::encode_status(out, id, error, data);
  return out;
}

Bytes with_bad_checksum(Bytes packet) {
  if (!packet.empty()) packet.back() = static_cast<std::uint8_t>(~packet.back());
  return packet;
}

Bytes with_garbage_prefix(Bytes packet, Bytes garbage) {
  garbage.insert(garbage.end(), packet.begin(), packet.end());
  return garbage;
}

std::vector<std::uint8_t> default_table(const proto::ControlTable& table, std::uint8_t id) {
  std::vector<std::uint8_t> t(table.length, 0);
  for (const auto& r : table.registers) {
    if (!r.has_default) continue;
    if (r.size == 2 && r.address + 1u < t.size())
      proto::write_word(&t[r.address], r.default_value);
    else if (r.address < t.size())
      t[r.address] = static_cast<std::uint8_t>(r.default_value);
  }
  proto::write_word(&t[proto::common::kModelNumber], table.model_number);
  t[proto::common::kId] = id;
  return t;
}

ScriptedPeer::ScriptedPeer() {
  master_fd_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master_fd_ < 0) {
    error_ = std::string("posix_openpt: ") + std::strerror(errno);
    return;
  }
  if (::grantpt(master_fd_) != 0 || ::unlockpt(master_fd_) != 0) {
    error_ = std::string("grantpt/unlockpt: ") + std::strerror(errno);
    ::close(master_fd_);
    master_fd_ = -1;
    return;
  }
  char name[128];
  if (::ptsname_r(master_fd_, name, sizeof name) != 0) {
    error_ = std::string("ptsname_r: ") + std::strerror(errno);
    ::close(master_fd_);
    master_fd_ = -1;
    return;
  }
  slave_path_ = name;
  termios tio{};
  if (::tcgetattr(master_fd_, &tio) == 0) {
    ::cfmakeraw(&tio);
    ::tcsetattr(master_fd_, TCSANOW, &tio);
  }
  // Keep a slave fd so the master never sees a hang-up between clients, and make it raw from the start
  // (the default slave termios echo and translate).
  slave_keepalive_fd_ = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC | O_NONBLOCK);
  if (slave_keepalive_fd_ >= 0 && ::tcgetattr(slave_keepalive_fd_, &tio) == 0) {
    ::cfmakeraw(&tio);
    ::tcsetattr(slave_keepalive_fd_, TCSANOW, &tio);
  }
  thread_ = std::thread([this] { run(); });
}

ScriptedPeer::~ScriptedPeer() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (master_fd_ >= 0) ::close(master_fd_);
  if (slave_keepalive_fd_ >= 0) ::close(slave_keepalive_fd_);
}

void ScriptedPeer::vanish() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  std::lock_guard lock(write_mutex_);
  if (master_fd_ >= 0) ::close(master_fd_);
  if (slave_keepalive_fd_ >= 0) ::close(slave_keepalive_fd_);
  master_fd_ = slave_keepalive_fd_ = -1;
}

void ScriptedPeer::add_device(std::uint8_t id, std::vector<std::uint8_t> table) {
  std::lock_guard lock(mutex_);
  devices_[id] = std::move(table);
}

void ScriptedPeer::add_mx28(std::uint8_t id) { add_device(id, default_table(proto::mx28_table(), id)); }
void ScriptedPeer::add_cm730() { add_device(proto::cm730::kId, default_table(proto::cm730_table(), proto::cm730::kId)); }

void ScriptedPeer::remove_device(std::uint8_t id) {
  std::lock_guard lock(mutex_);
  devices_.erase(id);
}

std::vector<std::uint8_t> ScriptedPeer::table(std::uint8_t id) const {
  std::lock_guard lock(mutex_);
  auto it = devices_.find(id);
  return it == devices_.end() ? std::vector<std::uint8_t>{} : it->second;
}

void ScriptedPeer::poke(std::uint8_t id, std::uint8_t address, std::span<const std::uint8_t> bytes) {
  std::lock_guard lock(mutex_);
  auto& t = devices_.at(id);
  for (std::size_t i = 0; i < bytes.size() && address + i < t.size(); ++i) t[address + i] = bytes[i];
}

void ScriptedPeer::set_script(Script script) {
  std::lock_guard lock(mutex_);
  script_ = std::move(script);
}

std::vector<Bytes> ScriptedPeer::requests() const {
  std::lock_guard lock(mutex_);
  return requests_;
}

std::size_t ScriptedPeer::request_count() const {
  std::lock_guard lock(mutex_);
  return requests_.size();
}

bool ScriptedPeer::wait_for_requests(std::size_t n, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return cv_.wait_for(lock, timeout, [&] { return requests_.size() >= n; });
}

void ScriptedPeer::clear_requests() {
  std::lock_guard lock(mutex_);
  requests_.clear();
}

void ScriptedPeer::send_raw(const Bytes& bytes) { send(Response{bytes}); }

void ScriptedPeer::send(const Response& r) {
  if (r.delay.count() > 0) std::this_thread::sleep_for(r.delay);
  std::lock_guard lock(write_mutex_);
  if (master_fd_ < 0) return;
  const std::size_t chunk = r.chunk_size ? r.chunk_size : r.bytes.size();
  for (std::size_t off = 0; off < r.bytes.size(); off += chunk) {
    if (off && r.chunk_gap.count() > 0) std::this_thread::sleep_for(r.chunk_gap);
    const std::size_t n = std::min(chunk, r.bytes.size() - off);
    std::size_t done = 0;
    while (done < n) {
      const ssize_t w = ::write(master_fd_, r.bytes.data() + off + done, n - done);
      if (w < 0) {
        if (errno == EINTR) continue;
        return;
      }
      done += static_cast<std::size_t>(w);
    }
  }
}

// Caller holds mutex_.
std::optional<Response> ScriptedPeer::default_reply(const proto::Frame& f) {
  using I = proto::Instruction;
  const auto instr = static_cast<I>(f.code);
  if (f.id == proto::kBroadcastId) {
    if (instr == I::SyncWrite) {
      if (auto req = proto::parse_sync_write(f)) {
        for (auto& [id, t] : devices_)
          if (auto slice = req->slice_for(id))
            for (std::size_t i = 0; i < slice->size() && req->address + i < t.size(); ++i)
              t[req->address + i] = (*slice)[i];
      }
      return std::nullopt;
    }
    if (instr == I::Write) {
      if (auto req = proto::parse_write(f))
        for (auto& [id, t] : devices_)
          for (std::size_t i = 0; i < req->data.size() && req->address + i < t.size(); ++i)
            t[req->address + i] = req->data[i];
      return std::nullopt;
    }
    if (instr == I::BulkRead) {
      std::vector<proto::BulkReadEntry> entries;
      if (!proto::parse_bulk_read(f, entries)) return std::nullopt;
      Response r;
      for (const auto& e : entries) {
        auto it = devices_.find(e.id);
        if (it == devices_.end()) break;  // the chain stops at a silent device
        const auto& t = it->second;
        if (e.address + e.length > t.size()) break;
        const auto p = status_packet(e.id, 0, std::span(t).subspan(e.address, e.length));
        r.bytes.insert(r.bytes.end(), p.begin(), p.end());
      }
      if (r.bytes.empty()) return std::nullopt;
      return r;
    }
    return std::nullopt;
  }
  auto it = devices_.find(f.id);
  if (it == devices_.end()) return std::nullopt;
  auto& t = it->second;
  switch (instr) {
    case I::Ping:
    case I::Action:
    case I::Reset: return Response{status_packet(f.id, 0)};
    case I::Read: {
      auto req = proto::parse_read(f);
      if (!req) return Response{status_packet(f.id, proto::error_bit::kInstruction)};
      if (req->address + req->length > t.size()) return Response{status_packet(f.id, proto::error_bit::kRange)};
      return Response{status_packet(f.id, 0, std::span(t).subspan(req->address, req->length))};
    }
    case I::Write:
    case I::RegWrite: {
      auto req = proto::parse_write(f);
      if (!req) return Response{status_packet(f.id, proto::error_bit::kInstruction)};
      if (req->address + req->data.size() > t.size()) return Response{status_packet(f.id, proto::error_bit::kRange)};
      if (instr == I::Write)
        std::copy(req->data.begin(), req->data.end(), t.begin() + req->address);
      return Response{status_packet(f.id, 0)};
    }
    default: return Response{status_packet(f.id, proto::error_bit::kInstruction)};
  }
}

void ScriptedPeer::run() {
  proto::StreamParser parser(proto::ParserLimits{255, true, 8192});
  std::uint8_t buf[1024];
  while (!stop_) {
    pollfd p{master_fd_, POLLIN, 0};
    const int pr = ::poll(&p, 1, 10);
    if (pr <= 0) continue;
    const ssize_t n = ::read(master_fd_, buf, sizeof buf);
    if (n <= 0) {
      if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));  // EIO: no slave open (cannot happen with keepalive)
      continue;
    }
    parser.feed(std::span<const std::uint8_t>(buf, static_cast<std::size_t>(n)));
    for (;;) {
      const auto ev = parser.next();
      if (ev.kind == proto::ParseEvent::Kind::NeedMore) break;
      if (ev.kind != proto::ParseEvent::Kind::Frame) continue;
      std::optional<Response> reply;
      Script script;
      {
        std::lock_guard lock(mutex_);
        requests_.emplace_back(ev.frame.raw.begin(), ev.frame.raw.end());
        reply = default_reply(ev.frame);
        script = script_;
      }
      cv_.notify_all();
      if (script) reply = script(ev.frame, std::move(reply));
      if (reply) send(*reply);
    }
  }
}

}  // namespace darwin::hil::test
