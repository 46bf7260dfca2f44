// SPDX-License-Identifier: MIT
#pragma once
// Unix stream socket server of the socket protocol (proto/socket-protocol.md): one
// JSON object per line both ways, gpsd-like. Runs on the daemon's I/O thread only
// (JSON is built here, never on the real-time loop). Single-threaded, non-blocking:
// no call waits on a client; a slow client loses messages (counted), never stalls
// the server or the other clients.
//
// How the daemon drives it (one I/O thread), as an io::Output:
//
//   SocketServer server(params, callbacks);          // or SocketServer(fd, ...) from
//   if (!server.ok()) { log(server.error()); ... }   //   sd_listen_fds (socket activation)
//   server.serve_stats(sections);                    // what "stats" answers
//   for (;;) {                                       // epoll on server.poll_fd()
//     server.on_sample(s);                           // every snapshot, in order: watch /
//                                                    //   raw streams, the "get" value
//     server.end_of_samples();                       // the batch's messages: one send a client
//     server.on_poll(now_s);                         // accept, read commands, flush backlogs
//   }
//
// Standalone (tests, tools) poll(timeout_ms) waits on its own epoll set instead.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "command.hpp"
#include "counter_table.hpp"
#include "json_encode.hpp"
#include "output.hpp"
#include "snapshot.hpp"

namespace att::io {

// [socket] in attituded.toml (the config parser reads straight into it), but for
// max_line_bytes, default_watch_rate_hz and loop_rate_hz (the daemon sets that one from
// [loop] rate_hz). The defaults here are the documented ones.
struct SocketServerParams {
  std::string path = "/run/attituded/attituded.sock";  // parent directory must exist
  int mode = 0660;                                     // permission bits of the socket file
  int max_clients = 32;                                // clients beyond get ERROR and are closed
  int max_clients_per_user = 16;              // connections of one uid (SO_PEERCRED); root and the
                                              // daemon's own uid are not counted
  double idle_timeout_s = 60.0;               // a client that streams nothing and sends no command
                                              // for this long is closed, s; 0 = never
  std::size_t send_buffer_bytes = 64 * 1024;  // per client backlog cap, bytes
  std::size_t max_line_bytes = 4096;          // longer command line: ERROR, then close
  double loop_rate_hz = 200.0;                // stream rates are capped to this, Hz
  double default_watch_rate_hz = 10.0;        // "watch" without rate_hz, Hz
};

struct SocketServerCallbacks {
  std::function<ReloadResult()> reload;       // "reload"; empty: ERROR "not supported"
  std::function<void(std::string_view)> log;  // warnings; may be empty
  std::function<std::string()> config;        // "config": the CONFIG line; empty: ERROR
};

// Connections of root and of the daemon's own uid beyond max_clients: the operator's
// "stats" always finds a slot.
inline constexpr int kAdminSlots = 2;
// "reload" per connection: a burst of kReloadBurst, then one per kReloadInterval_s; a
// reload beyond gets ERROR (it would read files, stall the I/O thread and log a line).
inline constexpr double kReloadBurst = 3.0;
inline constexpr double kReloadInterval_s = 1.0;

// Never reset by the library.
struct SocketServerCounters {
  std::uint64_t connects = 0;           // accepted connections, rejected ones included
  std::uint64_t rejected = 0;           // closed at once because of max_clients
  std::uint64_t rejected_per_user = 0;  // closed at once because of max_clients_per_user
  std::uint64_t idle_closed = 0;        // closed after idle_timeout_s without a command
  std::uint64_t reloads_refused = 0;    // "reload" beyond a connection's rate
  std::uint64_t disconnects = 0;        // closed connections (any reason)
  std::uint64_t commands = 0;           // command lines answered
  std::uint64_t errors = 0;             // ERROR replies plus socket errors
  std::uint64_t dropped_messages = 0;   // stream messages not queued: a client's backlog was full
  std::uint64_t overlong_lines = 0;     // clients closed for a line over max_line_bytes
};

// STATS "socket" keys of the counters.
inline constexpr CounterField<SocketServerCounters> kSocketServerCounterFields[] = {
    {"connects", &SocketServerCounters::connects},
    {"rejected", &SocketServerCounters::rejected},
    {"rejected_per_user", &SocketServerCounters::rejected_per_user},
    {"idle_closed", &SocketServerCounters::idle_closed},
    {"reloads_refused", &SocketServerCounters::reloads_refused},
    {"disconnects", &SocketServerCounters::disconnects},
    {"commands", &SocketServerCounters::commands},
    {"errors", &SocketServerCounters::errors},
    {"dropped_messages", &SocketServerCounters::dropped_messages},
    {"overlong_lines", &SocketServerCounters::overlong_lines},
};

class SocketServer final : public Output {
 public:
  // Listens on params.path: a stale socket file there is unlinked (an error if a
  // server answers on it, or if the path is not a socket); chmod to params.mode.
  // The file is removed by stop() / the destructor.
  explicit SocketServer(const SocketServerParams& params, SocketServerCallbacks callbacks = {});
  // Adopts a listening stream socket, e.g. SD_LISTEN_FDS_START from sd_listen_fds().
  // The server owns and closes the fd; the path is not unlinked (systemd owns it).
  SocketServer(int listen_fd, const SocketServerParams& params,
               SocketServerCallbacks callbacks = {});
  ~SocketServer() override;
  SocketServer(const SocketServer&) = delete;
  SocketServer& operator=(const SocketServer&) = delete;

  // False when the listening socket could not be set up; error() says why.
  bool ok() const { return listen_fd_ >= 0 && epoll_fd_ >= 0; }
  const std::string& error() const { return error_; }

  // "stats" answers {"class":"STATS", name: fn(), ...} with the sections in the order
  // added. fn runs on the I/O thread at each "stats"; an exception in it becomes ERROR
  // to that client. Its own section (stats_json()) is there only when added.
  void add_stats_section(std::string name, std::function<nlohmann::json()> fn);
  // Output: replaces the sections with the daemon's.
  void serve_stats(const StatsSections& sections) override { stats_sections_ = sections; }

  // Output: "socket".
  std::string_view name() const override { return "socket"; }
  // Epoll set of the listening socket and every client (readable when poll has work).
  int epoll_fd() const { return epoll_fd_; }
  int poll_fd() const override { return epoll_fd_; }
  // Output: poll(0), whatever the time.
  void on_poll(double now_s) override;
  // Waits up to timeout_ms (0: no wait, -1: forever) and handles what is ready:
  // accepts, reads and answers command lines, flushes backlogs, closes (idle clients
  // too, on CLOCK_MONOTONIC). Returns the number of events handled.
  int poll(int timeout_ms);
  // One published snapshot, in seq order: queues ATTITUDE / RAW for the clients whose
  // watch / raw rate falls due (decimation on the snapshot's t_s), and keeps it for "get".
  // The queued messages go out at end_of_samples() (or the next poll), so a client gets
  // one send per batch whatever is due for it: ATTITUDE and RAW of a sample, or several
  // samples drained at once. A client's queue is offered to the kernel before a message
  // would overflow its backlog cap, so queueing drops nothing that sending at once would
  // have delivered.
  void on_sample(const AttitudeSnapshot& snap) override;
  void end_of_samples() override;
  // Sample time from which the next ATTITUDE or RAW message to any client falls due
  // (rate_gate_next_due_s): +inf with no stream on, -inf when the next sample is due.
  double next_output_due_s() const override;
  // Closes every client and the listening socket; removes the socket file it created.
  void stop();
  void shutdown() override { stop(); }

  std::size_t clients() const { return clients_.size(); }
  const SocketServerCounters& counters() const { return counters_; }
  // STATS "socket" section: clients, every counter, per_client [{uid, dropped,
  // backlog_bytes, watch_hz, raw_hz}].
  nlohmann::json stats_json() const override;

 private:
  struct Client;

  void setup_epoll();
  void accept_clients();
  std::string admission_refusal(unsigned uid, bool admin, bool* per_user) const;
  void close_idle(double now_s);
  bool take_reload_token(Client* c, double now_s);
  void handle_client_event(Client* c, std::uint32_t events);
  void read_client(Client* c);
  void handle_line(Client* c, std::string_view line);
  void handle_command(Client* c, const Command& cmd);
  void handle_lines(Client* c);
  void send_line(Client* c, std::string_view line);
  void send_stream(Client* c, std::string_view line);
  void send_error(Client* c, std::string_view message);
  void flush(Client* c);
  void flush_queued();
  void update_events(Client* c);
  void close_client(Client* c);
  void sweep_closed();
  Client* find_client(int fd);

  SocketServerParams params_;
  SocketServerCallbacks callbacks_;
  StatsSections stats_sections_;
  std::string error_;
  std::string bound_path_;  // unlinked at stop(); empty for an adopted fd
  int listen_fd_ = -1;
  int epoll_fd_ = -1;
  std::vector<std::unique_ptr<Client>> clients_;
  AttitudeSnapshot latest_{};
  bool have_latest_ = false;
  bool any_queued_ = false;  // some client holds stream messages not yet sent
  SocketServerCounters counters_;
};

// [socket] in the output registry: its keys (path, mode, max_clients,
// max_clients_per_user, idle_timeout_s, send_buffer_bytes) and the server built from
// them. Under systemd socket activation the listening socket is systemd's (LISTEN_FDS).
SocketServerParams parse_socket_section(TomlSection& section);
std::unique_ptr<Output> make_socket_server(const SocketServerParams& params, const OutputEnv& env,
                                           std::string* error);
inline constexpr OutputEntry kSocketOutput = {
    "socket", true, [](TomlSection& s) { return std::any(parse_socket_section(s)); },
    [](const SectionConfigs& c, const OutputEnv& env, std::string* error) {
      return make_socket_server(c.get<SocketServerParams>("socket"), env, error);
    }};

}  // namespace att::io
