#pragma once
// One function per attitudectl subcommand; main.cpp only parses options.
#include <cstdint>
#include <string>

namespace att::ctl {

struct ReplayOptions {
  std::string input = "-";
  std::string output = "-";
  std::string config;
  std::string plot;  // PNG of accel-only angle against the filter output
};
int run_replay(const ReplayOptions& o);

// Exit codes of the client commands.
inline constexpr int kExitDaemonError = 1;  // the daemon answered ERROR
inline constexpr int kExitUsage = 2;
inline constexpr int kExitNoDaemon = 3;     // cannot connect, or the connection broke

struct ClientOptions {
  std::string socket = "/run/attituded/attituded.sock";
  bool json = false;  // print the protocol lines as received
};
struct StreamOptions {
  double rate_hz = 10.0;
  std::uint64_t count = 0;   // stop after this many messages (0 = never)
  double duration_s = 0.0;   // stop after this long (0 = never)
};
int run_get(const ClientOptions& o);
int run_stats(const ClientOptions& o);
int run_reload(const ClientOptions& o);
int run_stream(const ClientOptions& o, const StreamOptions& s, bool raw);
// Renders replay output (CSV text) to a PNG with gnuplot. Returns an exit code.
int plot_replay(const std::string& att_csv, const std::string& png);

}  // namespace att::ctl
