#pragma once
// One function per attitudectl subcommand; main.cpp only parses options.
#include <string>

namespace att::ctl {

struct ReplayOptions {
  std::string input = "-";
  std::string output = "-";
  std::string config;
  std::string plot;  // PNG of accel-only angle against the filter output
};
int run_replay(const ReplayOptions& o);
// Renders replay output (CSV text) to a PNG with gnuplot. Returns an exit code.
int plot_replay(const std::string& att_csv, const std::string& png);

}  // namespace att::ctl
