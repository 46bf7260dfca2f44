// SPDX-License-Identifier: MIT
#include "output.hpp"

#include <cmath>

#include "ifname.hpp"
#include "toml_reader.hpp"

namespace att::io {

double deliver_samples(SnapshotRing& ring, const Outputs& outputs, double last_t_s,
                       std::uint64_t seq_offset) {
  AttitudeSnapshot snap;
  bool any = false;
  while (ring.pop(&snap)) {
    snap.seq += seq_offset;
    for (const auto& out : outputs) out->on_sample(snap);
    last_t_s = snap.t_s;
    any = true;
  }
  if (any) {
    for (const auto& out : outputs) out->end_of_samples();
  }
  return last_t_s;
}

double earliest_output_due_s(const Outputs& outputs) {
  double due_s = HUGE_VAL;
  for (const auto& out : outputs) due_s = std::fmin(due_s, out->next_output_due_s());
  return due_s;
}

double samples_until_due(double due_s, double last_sample_t_s, double period_s,
                         double max_samples) {
  if (!(due_s < HUGE_VAL)) return max_samples;
  const double n = std::ceil((due_s - last_sample_t_s) / period_s - 0.75);
  return std::fmin(std::fmax(n, 1.0), max_samples);
}

void read_interface(TomlSection& s, std::string* interface) {
  if (!s.get_string("interface", interface)) return;
  if (const std::string why = interface_name_error(*interface); !why.empty())
    s.error(s.node("interface"), "interface", why);
}

}  // namespace att::io
