// SPDX-License-Identifier: MIT
#pragma once
// The one table of outputs. Each entry (output.hpp's OutputEntry, beside its sender)
// names an output, parses its config section and builds it; the config and the daemon
// run the table and know no output by name.
// Adding an output: its file pair in daemon/io (an io::Output with its params, its
// parse_*_section, its make_* and its OutputEntry), one row in output_registry.cpp, and
// its keys in etc/attituded.toml and attituded.toml(5).
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "output.hpp"
#include "section_configs.hpp"

namespace att::io {

// The outputs attituded has, in the order they get samples and appear in STATS (and
// their sections in the config's settings).
std::span<const OutputEntry> output_registry();

// Every output's parsed section: whether it runs, and its params by output name
// (params.get<CanSenderParams>("can")). Built by the config parser from the registry;
// a default-constructed one runs the outputs enabled by default, each with the
// defaults of its params.
struct OutputSections {
  OutputSections();
  bool enabled(std::string_view name) const;
  void set_enabled(std::string_view name, bool on);
  SectionConfigs params;

 private:
  std::vector<std::string> enabled_;  // names of the outputs that run
};

// Builds every output of `table` that `sections` enables, in table order, into
// *outputs. False when one cannot start: *error is "<name>: <why>".
bool make_outputs(std::span<const OutputEntry> table, const OutputSections& sections,
                  const OutputEnv& env, Outputs* outputs, std::string* error);

}  // namespace att::io
