#pragma once
// Unix stream socket server of the socket protocol (proto/socket-protocol.md): one
// JSON object per line both ways, gpsd-like. Runs on the daemon's I/O thread only
// (JSON is built here, never on the real-time loop). Single-threaded, non-blocking:
// no call waits on a client; a slow client loses messages (counted), never stalls
// the server or the other clients.
//
// How the daemon drives it (one I/O thread):
//
//   SocketServer server(params, callbacks);          // or SocketServer(fd, ...) from
//   if (!server.ok()) { log(server.error()); ... }   //   sd_listen_fds (socket activation)
//   server.add_stats_section("loop", [&] { return loop_stats_json(); });
//   server.add_stats_section("can", [&] { return can_stats_json(can); });
//   for (;;) {
//     server.poll(timeout_ms);                  // accept, read commands, flush backlogs
//     AttitudeSnapshot s;
//     while (handoff.stream.pop(&s)) {          // every snapshot, in order
//       server.on_tick(s);                      // watch / raw streams
//       can.on_tick(s);
//     }
//     can.poll(now_s);
//     ...watchdog from handoff.heartbeat...
//   }
//
// server.epoll_fd() is readable whenever poll(0) has work, so it can also be nested in
// the daemon's own epoll set instead of calling poll(timeout_ms) directly.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "command.hpp"
#include "snapshot.hpp"

namespace att::io {

// Project version, "0.1.0" (CMake PROJECT_VERSION): VERSION's "release".
std::string_view project_release();
inline constexpr int kSocketProtoVersion = 1;

// Mirrors att::SocketConfig ([socket] in attituded.toml) plus the loop rate.
struct SocketServerParams {
  std::string path = "/run/attituded/attituded.sock";  // parent directory must exist
  int mode = 0660;                                     // permission bits of the socket file
  int max_clients = 32;                                // clients beyond get ERROR and are closed
  std::size_t send_buffer_bytes = 64 * 1024;           // per client backlog cap, bytes
  std::size_t max_line_bytes = 4096;                   // longer command line: ERROR, then close
  double loop_rate_hz = 200.0;                         // stream rates are capped to this, Hz
  double default_watch_rate_hz = 10.0;                 // "watch" without rate_hz, Hz
};

struct ReloadResult {
  bool ok = true;
  std::string message;  // why it failed (ERROR "message"), unused when ok
};

struct SocketServerCallbacks {
  std::function<ReloadResult()> reload;       // "reload"; empty: ERROR "not supported"
  std::function<void(std::string_view)> log;  // warnings; may be empty
};

// Never reset by the library.
struct SocketServerCounters {
  std::uint64_t connects = 0;          // accepted connections, rejected ones included
  std::uint64_t rejected = 0;          // closed at once because of max_clients
  std::uint64_t disconnects = 0;       // closed connections (any reason)
  std::uint64_t commands = 0;          // command lines answered
  std::uint64_t errors = 0;            // ERROR replies plus socket errors
  std::uint64_t dropped_messages = 0;  // messages not queued: a client's backlog was full
  std::uint64_t overlong_lines = 0;    // clients closed for a line over max_line_bytes
};

class SocketServer {
 public:
  // Listens on params.path: a stale socket file there is unlinked (an error if a
  // server answers on it, or if the path is not a socket); chmod to params.mode.
  // The file is removed by stop() / the destructor.
  explicit SocketServer(const SocketServerParams& params, SocketServerCallbacks callbacks = {});
  // Adopts a listening stream socket, e.g. SD_LISTEN_FDS_START from sd_listen_fds().
  // The server owns and closes the fd; the path is not unlinked (systemd owns it).
  SocketServer(int listen_fd, const SocketServerParams& params,
               SocketServerCallbacks callbacks = {});
  ~SocketServer();
  SocketServer(const SocketServer&) = delete;
  SocketServer& operator=(const SocketServer&) = delete;

  // False when the listening socket could not be set up; error() says why.
  bool ok() const { return listen_fd_ >= 0 && epoll_fd_ >= 0; }
  const std::string& error() const { return error_; }

  // A STATS section: {"class":"STATS", name: fn(), ..., "socket": {...}}. fn runs on
  // the I/O thread at each "stats"; an exception in it becomes ERROR to that client.
  void add_stats_section(std::string name, std::function<nlohmann::json()> fn);

  // Epoll set of the listening socket and every client (readable when poll has work).
  int epoll_fd() const { return epoll_fd_; }
  // Waits up to timeout_ms (0: no wait, -1: forever) and handles what is ready:
  // accepts, reads and answers command lines, flushes backlogs, closes. Returns the
  // number of events handled.
  int poll(int timeout_ms);
  // One published snapshot, in seq order: sends ATTITUDE / RAW to the clients whose
  // watch / raw rate falls due (decimation on the snapshot's t_s), and keeps it for "get".
  void on_tick(const AttitudeSnapshot& snap);
  // Sample time from which the next ATTITUDE or RAW message to any client falls due
  // (rate_gate_next_due_s): +inf with no stream on, -inf when the next sample is due.
  double next_output_due_s() const;
  // Closes every client and the listening socket; removes the socket file it created.
  void stop();

  std::size_t clients() const { return clients_.size(); }
  const SocketServerCounters& counters() const { return counters_; }
  // STATS "socket" section: clients, connects, rejected, disconnects, commands, errors,
  // dropped_messages, overlong_lines, per_client [{dropped, backlog_bytes, watch_hz, raw_hz}].
  nlohmann::json socket_stats_json() const;

 private:
  struct Client;
  struct StatsSection;

  void setup_epoll();
  void accept_clients();
  void handle_client_event(Client* c, std::uint32_t events);
  void read_client(Client* c);
  void handle_line(Client* c, std::string_view line);
  void handle_command(Client* c, const Command& cmd);
  void send_line(Client* c, std::string_view line);
  void send_error(Client* c, std::string_view message);
  void flush(Client* c);
  void set_want_out(Client* c, bool want);
  void close_client(Client* c);
  void sweep_closed();
  Client* find_client(int fd);
  std::string stats_line();

  SocketServerParams params_;
  SocketServerCallbacks callbacks_;
  std::vector<StatsSection> stats_sections_;
  std::string error_;
  std::string bound_path_;  // unlinked at stop(); empty for an adopted fd
  int listen_fd_ = -1;
  int epoll_fd_ = -1;
  std::vector<std::unique_ptr<Client>> clients_;
  AttitudeSnapshot latest_{};
  bool have_latest_ = false;
  SocketServerCounters counters_;
};

// Lines of the protocol, also for tests and tools: each is one JSON object, no '\n'.
std::string version_line();
std::string attitude_line(const AttitudeSnapshot& s);
std::string raw_line(const AttitudeSnapshot& s);
std::string error_line(std::string_view message);

}  // namespace att::io
