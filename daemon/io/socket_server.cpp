// SPDX-License-Identifier: MIT
#include "socket_server.hpp"

#include <fcntl.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <systemd/sd-daemon.h>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <exception>
#include <nlohmann/json.hpp>

#include "drivers/clock.hpp"
#include "drivers/sensor_flags.hpp"
#include "rate_gate.hpp"
#include "toml_reader.hpp"

namespace att::io {

struct SocketServer::Client {
  int fd = -1;
  std::uint64_t id = 0;          // unique for the server's life: a late reload answer finds it
  unsigned uid = 0;              // of the peer (SO_PEERCRED)
  bool admin = false;            // root or the daemon's own uid: not counted per user
  double last_command_s = 0;     // CLOCK_MONOTONIC of the connect or the last command, s
  std::string in;                // bytes of the command line not yet complete
  std::string out;               // backlog not yet accepted by the kernel, <= send_buffer_bytes
  bool want_out = false;         // EPOLLOUT registered
  bool paused = false;           // backlog full: input not read until flush() makes room
  bool queued = false;           // stream messages in out not yet offered to the kernel
  bool closed = false;           // swept after the current event batch
  bool awaiting_reload = false;  // its "reload" is running: its next commands wait
  RateGate watch = rate_gate_off();
  RateGate raw = rate_gate_off();
  double watch_rate_hz = 0.0;  // effective, 0 = off
  double raw_rate_hz = 0.0;
  std::uint64_t dropped = 0;  // messages dropped for this client
};

namespace {

constexpr int kListenBacklog = 16;
constexpr int kMaxEvents = 64;
constexpr std::size_t kReadChunk = 4096;

// uid of a connected peer; false when the kernel does not say.
bool peer_uid(int fd, unsigned* uid) {
  ucred cred{};
  socklen_t len = sizeof cred;
  if (::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len) != 0) return false;
  *uid = cred.uid;
  return true;
}

bool fill_sockaddr(const std::string& path, sockaddr_un* addr) {
  *addr = sockaddr_un{};
  addr->sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof addr->sun_path) return false;
  std::memcpy(addr->sun_path, path.c_str(), path.size());
  return true;
}

// Removes a socket file nobody answers on. Empty string when the path is free now.
std::string clear_stale_socket(const std::string& path, const sockaddr_un& addr) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return {};  // nothing there
  if (!S_ISSOCK(st.st_mode)) return path + ": exists and is not a socket";
  const int probe = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (probe >= 0) {
    const int rc = ::connect(probe, reinterpret_cast<const sockaddr*>(&addr), sizeof addr);
    const int err = errno;
    ::close(probe);
    if (rc == 0 || err == EAGAIN || err == EINPROGRESS) {
      return path + ": another server is listening there";
    }
  }
  if (::unlink(path.c_str()) != 0)
    return path + ": cannot remove stale socket: " + errno_text(errno);
  return {};
}

}  // namespace

// ---------------------------------------------------------------------------- setup

SocketServer::SocketServer(const SocketServerParams& params, SocketServerCallbacks callbacks)
    : params_(params), callbacks_(std::move(callbacks)) {
  sockaddr_un addr{};
  if (!fill_sockaddr(params_.path, &addr)) {
    error_ = "socket path empty or too long: " + params_.path;
    return;
  }
  error_ = clear_stale_socket(params_.path, addr);
  if (!error_.empty()) return;
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    error_ = "socket(AF_UNIX): " + errno_text(errno);
    return;
  }
  // The socket is bound, given its mode and listening under a temporary name in the same
  // directory, then renamed to its path: a client that sees the path can connect.
  const std::string tmp = params_.path + "." + std::to_string(::getpid()) + ".tmp";
  sockaddr_un tmp_addr{};
  if (!fill_sockaddr(tmp, &tmp_addr)) {
    error_ = "socket path too long for its temporary name: " + tmp;
    ::close(fd);
    return;
  }
  if (struct stat st{}; ::lstat(tmp.c_str(), &st) == 0 && S_ISSOCK(st.st_mode))
    ::unlink(tmp.c_str());  // left by a crashed daemon with our pid
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&tmp_addr), sizeof tmp_addr) != 0) {
    error_ = params_.path + ": bind " + tmp + ": " + errno_text(errno);
    ::close(fd);
    return;
  }
  bound_path_ = tmp;
  const char* step = nullptr;  // the step that failed
  if (::chmod(tmp.c_str(), static_cast<mode_t>(params_.mode)) != 0)
    step = "chmod";
  else if (::listen(fd, kListenBacklog) != 0)
    step = "listen";
  else if (::rename(tmp.c_str(), params_.path.c_str()) != 0)
    step = "rename";
  if (step) {
    error_ = params_.path + ": " + step + ": " + errno_text(errno);
    ::close(fd);
    ::unlink(tmp.c_str());
    bound_path_.clear();
    return;
  }
  bound_path_ = params_.path;
  listen_fd_ = fd;
  setup_epoll();
}

SocketServer::SocketServer(int listen_fd, const SocketServerParams& params,
                           SocketServerCallbacks callbacks)
    : params_(params), callbacks_(std::move(callbacks)) {
  int accepting = 0;
  socklen_t len = sizeof accepting;
  if (listen_fd < 0 || ::getsockopt(listen_fd, SOL_SOCKET, SO_ACCEPTCONN, &accepting, &len) != 0 ||
      !accepting) {
    error_ = "fd " + std::to_string(listen_fd) + " is not a listening socket";
    if (listen_fd >= 0) ::close(listen_fd);
    return;
  }
  const int fl = ::fcntl(listen_fd, F_GETFL);
  if (fl < 0 || ::fcntl(listen_fd, F_SETFL, fl | O_NONBLOCK) != 0) {
    error_ = "fcntl(O_NONBLOCK): " + errno_text(errno);
    ::close(listen_fd);
    return;
  }
  ::fcntl(listen_fd, F_SETFD, FD_CLOEXEC);
  listen_fd_ = listen_fd;
  setup_epoll();
}

void SocketServer::setup_epoll() {
  epoll_fd_ = ::epoll_create1(EPOLL_CLOEXEC);
  if (epoll_fd_ < 0) {
    error_ = "epoll_create1: " + errno_text(errno);
    return;
  }
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.fd = listen_fd_;
  if (::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, listen_fd_, &ev) != 0) {
    error_ = "epoll_ctl(listen): " + errno_text(errno);
    ::close(epoll_fd_);
    epoll_fd_ = -1;
  }
}

SocketServer::~SocketServer() { stop(); }

void SocketServer::stop() {
  for (auto& c : clients_) close_client(c.get());
  clients_.clear();
  if (listen_fd_ >= 0) ::close(listen_fd_);
  listen_fd_ = -1;
  if (epoll_fd_ >= 0) ::close(epoll_fd_);
  epoll_fd_ = -1;
  if (!bound_path_.empty()) ::unlink(bound_path_.c_str());
  bound_path_.clear();
}

void SocketServer::add_stats_section(std::string name, std::function<nlohmann::json()> fn) {
  stats_sections_.push_back(StatsSection{std::move(name), std::move(fn)});
}

// ---------------------------------------------------------------------------- loop

int SocketServer::poll(int timeout_ms) {
  if (!ok()) return 0;
  flush_queued();
  epoll_event events[kMaxEvents];
  const int n = ::epoll_wait(epoll_fd_, events, kMaxEvents, timeout_ms);
  if (n < 0) {
    if (errno != EINTR) ++counters_.errors;
    return 0;
  }
  // Clients first, then accepts: a client that hung up in the same instant as a new one
  // connected is gone before max_clients is checked, whatever order epoll gave them in.
  bool listen_ready = false;
  for (int i = 0; i < n; ++i) {
    const epoll_event& ev = events[i];
    if (ev.data.fd == listen_fd_) {
      listen_ready = true;
    } else if (Client* c = find_client(ev.data.fd); c != nullptr && !c->closed) {
      handle_client_event(c, ev.events);
    }
  }
  sweep_closed();
  if (listen_ready) {
    accept_clients();
    sweep_closed();
  }
  close_idle(monotonic_s());
  return n;
}

void SocketServer::close_idle(double now_s) {
  if (params_.idle_timeout_s <= 0.0) return;
  bool any = false;
  for (auto& cp : clients_) {
    Client* c = cp.get();
    const bool streaming = c->watch_rate_hz > 0.0 || c->raw_rate_hz > 0.0;
    if (c->closed || streaming || now_s - c->last_command_s < params_.idle_timeout_s) continue;
    ++counters_.idle_closed;
    char msg[96];
    std::snprintf(msg, sizeof msg, "idle for %g s (idle_timeout_s): closed",
                  params_.idle_timeout_s);
    send_line(c, error_line(msg));  // not counted as an ERROR reply: the server's own
    close_client(c);
    any = true;
  }
  if (any) sweep_closed();
}

// Empty when a peer of uid may connect now, else the ERROR text.
std::string SocketServer::admission_refusal(unsigned uid, bool admin, bool* per_user) const {
  *per_user = false;
  const auto max_total = static_cast<std::size_t>(std::max(params_.max_clients, 0));
  if (admin) {
    if (clients_.size() < max_total + kAdminSlots) return {};
  } else if (clients_.size() < max_total) {
    const auto mine = std::count_if(clients_.begin(), clients_.end(), [&](const auto& c) {
      return !c->closed && !c->admin && c->uid == uid;
    });
    if (mine < params_.max_clients_per_user) return {};
    *per_user = true;
    return "too many clients of uid " + std::to_string(uid) + " (max_clients_per_user " +
           std::to_string(params_.max_clients_per_user) + ")";
  }
  return "too many clients (max_clients " + std::to_string(params_.max_clients) + ")";
}

bool SocketServer::take_reload_token(unsigned uid, double now_s) {
  const auto refill = [now_s](ReloadBucket* b) {
    b->tokens = std::min(kReloadBurst, b->tokens + (now_s - b->refill_s) / kReloadInterval_s);
    b->refill_s = now_s;
  };
  // Full buckets are forgotten, so the map holds only the uids that reloaded lately.
  for (auto it = reload_buckets_.begin(); it != reload_buckets_.end();) {
    refill(&it->second);
    it = it->first != uid && it->second.tokens >= kReloadBurst ? reload_buckets_.erase(it)
                                                               : std::next(it);
  }
  ReloadBucket& b =
      reload_buckets_.try_emplace(uid, ReloadBucket{kReloadBurst, now_s}).first->second;
  if (b.tokens < 1.0) return false;
  b.tokens -= 1.0;
  return true;
}

// A reload's answer, now or later: to its client if still connected, whose waiting
// commands are then answered.
void SocketServer::finish_reload(std::uint64_t client_id, const ReloadResult& r) {
  const auto it = std::find_if(clients_.begin(), clients_.end(),
                               [client_id](const auto& c) { return c->id == client_id; });
  if (it == clients_.end() || (*it)->closed) return;
  Client* c = it->get();
  c->awaiting_reload = false;
  if (r.ok)
    send_line(c, reload_ok_line(r.not_applied));
  else
    send_error(c, r.message.empty() ? "reload failed" : r.message);
  // Called from within handle_lines (the callback answered at once): it goes on by itself.
  if (!calling_reload_ && !c->closed) handle_lines(c);
}

void SocketServer::accept_clients() {
  for (;;) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        ++counters_.errors;
        if (callbacks_.log) callbacks_.log("socket: accept: " + errno_text(errno));
      }
      return;
    }
    ++counters_.connects;
    unsigned uid = 0;
    const bool known = peer_uid(fd, &uid);
    const bool admin = known && (uid == 0 || uid == ::geteuid());
    if (!known) uid = static_cast<unsigned>(-1);  // one anonymous "user"
    bool per_user = false;
    const std::string refusal = admission_refusal(uid, admin, &per_user);
    if (!refusal.empty()) {
      ++(per_user ? counters_.rejected_per_user : counters_.rejected);
      ++counters_.disconnects;
      const std::string line = error_line(refusal) + "\n";
      [[maybe_unused]] const ssize_t n =
          ::send(fd, line.data(), line.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
      ::close(fd);
      continue;
    }
    auto c = std::make_unique<Client>();
    c->fd = fd;
    c->id = next_client_id_++;
    c->uid = uid;
    c->admin = admin;
    c->last_command_s = monotonic_s();
    c->out.reserve(std::min<std::size_t>(params_.send_buffer_bytes, 64 * 1024));
    epoll_event ev{};
    ev.events = EPOLLIN | EPOLLRDHUP;
    ev.data.fd = fd;
    if (::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &ev) != 0) {
      ++counters_.errors;
      ++counters_.disconnects;
      ::close(fd);
      continue;
    }
    clients_.push_back(std::move(c));
    send_line(clients_.back().get(), version_line());
  }
}

void SocketServer::handle_client_event(Client* c, std::uint32_t events) {
  if (!c->paused && ((events & EPOLLIN) != 0 || (events & EPOLLRDHUP) != 0)) read_client(c);
  if (!c->closed && (events & EPOLLOUT) != 0) flush(c);
  // Room again: the commands that waited are answered, then reading resumes.
  if (!c->closed && c->paused && c->out.size() < params_.send_buffer_bytes) handle_lines(c);
  if (!c->closed && (events & (EPOLLHUP | EPOLLERR)) != 0) close_client(c);
}

void SocketServer::read_client(Client* c) {
  char buf[kReadChunk];
  for (;;) {
    const ssize_t n = ::recv(c->fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n == 0) {  // peer closed; an unterminated line is discarded
      close_client(c);
      return;
    }
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return;
      if (errno == EINTR) continue;
      if (errno != ECONNRESET) ++counters_.errors;
      close_client(c);
      return;
    }
    c->in.append(buf, static_cast<std::size_t>(n));
    handle_lines(c);
    if (c->closed || c->paused) return;
  }
}

// Answers the complete lines in c->in while the client's backlog has room. A client
// that does not read its replies is paused (its input no longer read, so the kernel
// holds its next commands back) until flush() has made room: every reply is sent
// whole, none dropped, and the backlog stays within send_buffer_bytes plus one reply.
void SocketServer::handle_lines(Client* c) {
  std::size_t start = 0;
  for (;;) {
    if (c->out.size() >= params_.send_buffer_bytes || c->awaiting_reload) break;
    const std::size_t nl = c->in.find('\n', start);
    const std::size_t len = (nl == std::string::npos ? c->in.size() : nl) - start;
    if (len > params_.max_line_bytes) {
      ++counters_.overlong_lines;
      send_error(c, "line longer than " + std::to_string(params_.max_line_bytes) + " bytes");
      close_client(c);
      return;
    }
    if (nl == std::string::npos) break;
    handle_line(c, std::string_view(c->in).substr(start, len));
    start = nl + 1;
    if (c->closed) return;
  }
  c->in.erase(0, start);
  const bool full = c->out.size() >= params_.send_buffer_bytes || c->awaiting_reload;
  if (full != c->paused) {
    c->paused = full;
    update_events(c);
  }
}

void SocketServer::handle_line(Client* c, std::string_view line) {
  if (line.find_first_not_of(" \t\r") == std::string_view::npos) return;  // blank
  const auto parsed = parse_command(line);
  if (const auto* err = std::get_if<CommandError>(&parsed)) {
    send_error(c, err->message);
    return;
  }
  ++counters_.commands;
  c->last_command_s = monotonic_s();
  try {
    handle_command(c, std::get<Command>(parsed));
  } catch (const std::exception& e) {  // a callback threw, or allocation failed
    send_error(c, std::string("internal error: ") + e.what());
  }
}

void SocketServer::handle_command(Client* c, const Command& cmd) {
  switch (cmd.kind) {
    case CommandKind::get:
      if (!have_latest_) {
        send_error(c, "no attitude yet");
      } else {
        send_line(c, attitude_line(latest_));
      }
      return;
    case CommandKind::watch:
    case CommandKind::raw: {
      const bool is_watch = cmd.kind == CommandKind::watch;
      double rate_hz = 0.0;
      if (cmd.enable) {
        rate_hz =
            cmd.rate_hz.value_or(is_watch ? params_.default_watch_rate_hz : params_.loop_rate_hz);
        rate_hz = std::min(rate_hz, params_.loop_rate_hz);
      }
      // At the loop rate every sample goes out, whatever the timestamp jitter (a time
      // gate at exactly the sample rate would drop early-stamped samples).
      const bool every_sample = rate_hz >= params_.loop_rate_hz;
      (is_watch ? c->watch : c->raw) =
          cmd.enable ? make_rate_gate(every_sample ? 0.0 : rate_hz) : rate_gate_off();
      (is_watch ? c->watch_rate_hz : c->raw_rate_hz) = rate_hz;
      send_line(c, watch_line(c->watch_rate_hz, c->raw_rate_hz));
      return;
    }
    case CommandKind::stats: send_line(c, stats_line(stats_sections_)); return;
    case CommandKind::reload: {
      if (!callbacks_.reload) {
        send_error(c, "reload not supported");
        return;
      }
      if (!take_reload_token(c->uid, c->last_command_s)) {
        ++counters_.reloads_refused;
        char msg[96];
        std::snprintf(msg, sizeof msg, "reload refused: at most one per %g s (burst %g)",
                      kReloadInterval_s, kReloadBurst);
        send_error(c, msg);
        return;
      }
      c->awaiting_reload = true;
      calling_reload_ = true;
      try {
        callbacks_.reload([this, id = c->id](const ReloadResult& r) { finish_reload(id, r); });
      } catch (...) {
        calling_reload_ = false;
        c->awaiting_reload = false;
        throw;
      }
      calling_reload_ = false;
      return;
    }
    case CommandKind::config:
      if (!callbacks_.config) {
        send_error(c, "config not supported");
      } else {
        send_line(c, callbacks_.config());
      }
      return;
  }
}

nlohmann::json SocketServer::stats_json() const {
  nlohmann::json per_client = nlohmann::json::array();
  for (const auto& c : clients_) {
    per_client.push_back({{"uid", c->uid},
                          {"dropped", c->dropped},
                          {"backlog_bytes", c->out.size()},
                          {"watch_hz", c->watch_rate_hz},
                          {"raw_hz", c->raw_rate_hz}});
  }
  nlohmann::json j = counters_json<SocketServerCounters>(counters_, kSocketServerCounterFields);
  j["clients"] = clients_.size();
  j["per_client"] = std::move(per_client);
  return j;
}

void SocketServer::on_poll(double now_s) {
  (void)now_s;
  poll(0);
}

void SocketServer::on_sample(const AttitudeSnapshot& snap) {
  latest_ = snap;
  have_latest_ = true;
  std::string att, raw;  // built at most once per tick, shared by the clients
  const bool stale = (snap.flags & kFlagStale) != 0;
  for (auto& cp : clients_) {
    Client* c = cp.get();
    if (c->closed) continue;
    if (rate_gate_pass(&c->watch, snap.seq, snap.t_s, snap.dt_s)) {
      if (att.empty()) att = attitude_line(snap);
      send_stream(c, att);
    }
    // RAW is the chip's data: a stale tick has none to send (its seq gap shows it).
    if (!c->closed && !stale && rate_gate_pass(&c->raw, snap.seq, snap.t_s, snap.dt_s)) {
      if (raw.empty()) raw = raw_line(snap);
      send_stream(c, raw);
    }
  }
}

void SocketServer::end_of_samples() { flush_queued(); }

void SocketServer::flush_queued() {
  if (!any_queued_) return;
  any_queued_ = false;
  for (auto& cp : clients_) {
    if (!cp->closed && cp->queued) flush(cp.get());
  }
  sweep_closed();
}

double SocketServer::next_output_due_s() const {
  double due = HUGE_VAL;
  for (const auto& c : clients_) {
    if (c->closed) continue;
    due = std::fmin(due, std::fmin(rate_gate_next_due_s(c->watch), rate_gate_next_due_s(c->raw)));
  }
  return due;
}

// ---------------------------------------------------------------------------- output

void SocketServer::send_error(Client* c, std::string_view message) {
  ++counters_.errors;
  send_line(c, error_line(message));
}

// A stream message (ATTITUDE, RAW) is queued whole or not at all: one that does not fit
// in the backlog is dropped (counted), so the stream stays framed in lines.
// It waits in the backlog for end_of_samples(), unless it would not fit: then the
// backlog is offered to the kernel first, and what the kernel refuses counts.
void SocketServer::send_stream(Client* c, std::string_view line) {
  if (c->closed) return;
  if (c->queued && c->out.size() + line.size() + 1 > params_.send_buffer_bytes) flush(c);
  if (c->closed) return;
  if (c->out.size() + line.size() + 1 > params_.send_buffer_bytes) {
    ++c->dropped;
    ++counters_.dropped_messages;
    return;
  }
  c->out.append(line);
  c->out.push_back('\n');
  c->queued = true;
  any_queued_ = true;
}

// A reply is always queued, whatever its size: the client waits for it. handle_lines()
// bounds the backlog by answering no further command while it is full.
void SocketServer::send_line(Client* c, std::string_view line) {
  if (c->closed) return;
  c->out.append(line);
  c->out.push_back('\n');
  flush(c);
}

void SocketServer::flush(Client* c) {
  c->queued = false;
  std::size_t sent = 0;
  while (sent < c->out.size()) {
    const ssize_t n =
        ::send(c->fd, c->out.data() + sent, c->out.size() - sent, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      if (errno != EPIPE && errno != ECONNRESET) ++counters_.errors;
      close_client(c);
      return;
    }
    sent += static_cast<std::size_t>(n);
  }
  c->out.erase(0, sent);
  if (c->want_out != !c->out.empty()) {
    c->want_out = !c->out.empty();
    update_events(c);
  }
}

// Epoll interest of a client: input unless paused, output while a backlog waits.
void SocketServer::update_events(Client* c) {
  epoll_event ev{};
  ev.events = (c->paused ? 0u : EPOLLIN | EPOLLRDHUP) | (c->want_out ? EPOLLOUT : 0u);
  ev.data.fd = c->fd;
  if (::epoll_ctl(epoll_fd_, EPOLL_CTL_MOD, c->fd, &ev) != 0) {
    ++counters_.errors;
    close_client(c);
  }
}

void SocketServer::close_client(Client* c) {
  if (c->closed) return;
  c->closed = true;
  ++counters_.disconnects;
  if (epoll_fd_ >= 0) ::epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, c->fd, nullptr);
  ::close(c->fd);
  c->fd = -1;
}

void SocketServer::sweep_closed() {
  std::erase_if(clients_, [](const std::unique_ptr<Client>& c) { return c->closed; });
}

SocketServer::Client* SocketServer::find_client(int fd) {
  for (auto& c : clients_) {
    if (c->fd == fd) return c.get();
  }
  return nullptr;
}

SocketServerParams parse_socket_section(TomlSection& s) {
  SocketServerParams c;
  if (s.get_string("path", &c.path)) {
    // sun_path holds 108 bytes including the terminator.
    if (c.path.size() < 2 || c.path.size() > 107 || c.path[0] != '/' ||
        c.path.find('\0') != std::string::npos)
      s.error(s.node("path"), "path", "must be an absolute path of 2 to 107 characters");
  }
  get_int_as(s, "mode", 0, 0777, &c.mode);
  get_int_as(s, "max_clients", 1, 1024, &c.max_clients);
  get_int_as(s, "max_clients_per_user", 1, 1024, &c.max_clients_per_user);
  s.get_double("idle_timeout_s", 0.0, 86400.0, &c.idle_timeout_s);
  get_int_as(s, "send_buffer_bytes", 4096, 16 * 1024 * 1024, &c.send_buffer_bytes);
  return c;
}

std::unique_ptr<Output> make_socket_server(const SocketServerParams& params, const OutputEnv& env,
                                           std::string* error) {
  SocketServerParams with_rate = params;
  with_rate.loop_rate_hz = env.loop_rate_hz;
  SocketServerCallbacks callbacks{env.reload, env.log, env.config};
  std::unique_ptr<SocketServer> server;
  const bool activated = sd_listen_fds(1) >= 1;  // 1: unsets LISTEN_FDS, ask once
  if (activated) {
    server = std::make_unique<SocketServer>(SD_LISTEN_FDS_START, with_rate, std::move(callbacks));
    if (env.info)
      env.info("socket: activated by systemd (fd " + std::to_string(SD_LISTEN_FDS_START) + ")");
  } else {
    server = std::make_unique<SocketServer>(with_rate, std::move(callbacks));
  }
  if (!server->ok()) {
    *error = server->error();
    return nullptr;
  }
  if (!activated && env.info) env.info("socket: " + params.path);  // listening
  return server;
}

}  // namespace att::io
