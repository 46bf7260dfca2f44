// attitudectl: talk to attituded, and run its pipeline offline.
#include <CLI/CLI.hpp>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"attitudectl: control and offline tools for attituded"};
  app.require_subcommand(1);
  app.set_version_flag("--version", ATT_VERSION);

  att::ctl::ReplayOptions replay;
  auto* r = app.add_subcommand("replay", "run a raw CSV recording through the daemon's pipeline");
  r->add_option("--input,-i", replay.input, "raw CSV (t_s,ax_g,...,temp_c), - for stdin")
      ->required();
  r->add_option("--output,-o", replay.output, "attitude CSV, - for stdout")->required();
  r->add_option("--config,-c", replay.config, "attituded.toml (only [filter], [sensor], [tempcal] used)");
  r->add_option("--plot", replay.plot, "write a PNG: accel-only angle against the filter output");

  CLI11_PARSE(app, argc, argv);
  if (app.got_subcommand(r)) return att::ctl::run_replay(replay);
  return 2;
}
