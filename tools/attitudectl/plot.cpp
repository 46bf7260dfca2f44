// Plots through gnuplot (Debian's gnuplot-nox), run directly (no shell) with a script
// on its standard input.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <iostream>

#include "commands.hpp"
#include "tempcal_file.hpp"

extern char** environ;

namespace att::ctl {

int plot_replay(const std::string&, const std::string& png) {
  std::cerr << "attitudectl: --plot " << png << ": plotting is not available in this build\n";
  return 1;
}

}  // namespace att::ctl
